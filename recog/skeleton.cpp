#include "recog/skeleton.h"

#include <algorithm>
#include <vector>

namespace palletlab::recog {
namespace {

bool IsSet(const cv::Mat& mask, int x, int y) {
  return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uchar>(y, x) != 0;
}

}  // namespace

int CountNeighbours(const cv::Mat& mask, int x, int y) {
  int count = 0;
  for (const cv::Point& step : kFreemanSteps) count += IsSet(mask, x + step.x, y + step.y);
  return count;
}

int ConnectivityNumber(const cv::Mat& mask, int x, int y) {
  // Neighbours in Freeman (cyclic) order; even codes are the 4-neighbours.
  std::array<int, 8> unset{};
  for (int c = 0; c < 8; ++c) {
    unset[c] = IsSet(mask, x + kFreemanSteps[c].x, y + kFreemanSteps[c].y) ? 0 : 1;
  }
  int number = 0;
  for (int c = 0; c < 8; c += 2) {
    number += unset[c] - unset[c] * unset[(c + 1) % 8] * unset[(c + 2) % 8];
  }
  return number;
}

void ThinToSkeleton(const cv::Mat& badness, cv::Mat& mask) {
  CV_Assert(badness.type() == CV_32F && mask.type() == CV_8U && badness.size() == mask.size());
  std::vector<cv::Point> candidates;
  for (int y = 0; y < mask.rows; ++y) {
    const uchar* row = mask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (row[x] != 0) candidates.emplace_back(x, y);
    }
  }
  std::stable_sort(
      candidates.begin(), candidates.end(), [&](const cv::Point& a, const cv::Point& b) {
        return badness.at<float>(a) > badness.at<float>(b);
      });
  // A removal can make a neighbour simple, so repeat until nothing changes (two or three passes
  // on zero-crossing contours, which are at most two pixels thick).
  for (int pass = 0; pass < 8; ++pass) {
    bool changed = false;
    for (const cv::Point& p : candidates) {
      if (mask.at<uchar>(p) == 0) continue;
      // Isolated pixels go; end points stay so that lines do not shrink.
      const int neighbours = CountNeighbours(mask, p.x, p.y);
      if (neighbours == 0 || (neighbours >= 2 && ConnectivityNumber(mask, p.x, p.y) == 1)) {
        mask.at<uchar>(p) = 0;
        changed = true;
      }
    }
    if (!changed) break;
    candidates.erase(std::remove_if(candidates.begin(),
                                    candidates.end(),
                                    [&](const cv::Point& p) { return mask.at<uchar>(p) == 0; }),
                     candidates.end());
  }
}

}  // namespace palletlab::recog
