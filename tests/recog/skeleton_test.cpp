#include "recog/skeleton.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

namespace palletlab::recog {
namespace {

// The thinning as first written, pixel by pixel: the oracle for ThinToSkeleton's sorted keys,
// padded mask and lookup tables.
void ReferenceThin(const cv::Mat& badness, cv::Mat& mask) {
  std::vector<cv::Point> candidates;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask.at<uchar>(y, x) != 0) candidates.emplace_back(x, y);
    }
  }
  std::stable_sort(
      candidates.begin(), candidates.end(), [&](const cv::Point& a, const cv::Point& b) {
        return badness.at<float>(a) > badness.at<float>(b);
      });
  for (int pass = 0; pass < 8; ++pass) {
    bool changed = false;
    for (const cv::Point& p : candidates) {
      if (mask.at<uchar>(p) == 0) continue;
      const int neighbours = CountNeighbours(mask, p.x, p.y);
      if (neighbours == 0 || (neighbours >= 2 && ConnectivityNumber(mask, p.x, p.y) == 1)) {
        mask.at<uchar>(p) = 0;
        changed = true;
      }
    }
    if (!changed) break;
  }
}

TEST(ConnectivityNumber, CountsTheGroupsOfNeighbours) {
  cv::Mat mask = cv::Mat::zeros(5, 5, CV_8U);
  mask.at<uchar>(2, 2) = 255;
  EXPECT_EQ(ConnectivityNumber(mask, 2, 2), 0);  // isolated
  mask.at<uchar>(2, 3) = 255;
  EXPECT_EQ(ConnectivityNumber(mask, 2, 2), 1);  // end point
  mask.at<uchar>(2, 1) = 255;
  EXPECT_EQ(ConnectivityNumber(mask, 2, 2), 2);  // inside a line
  mask.at<uchar>(1, 2) = 255;
  EXPECT_EQ(ConnectivityNumber(mask, 2, 2), 1);  // up touches right and left diagonally
  mask.at<uchar>(1, 2) = 0;
  mask.at<uchar>(2, 1) = 0;
  mask.at<uchar>(1, 1) = 255;
  mask.at<uchar>(3, 1) = 255;
  EXPECT_EQ(ConnectivityNumber(mask, 2, 2), 3);  // right, up-left, down-left: a Y
  EXPECT_EQ(CountNeighbours(mask, 2, 2), 3);
  // At the border, outside counts as unset.
  EXPECT_EQ(CountNeighbours(mask, 0, 0), 1);  // (1, 1)
  mask.at<uchar>(0, 1) = 255;
  EXPECT_EQ(CountNeighbours(mask, 0, 0), 2);  // (1, 0) and (1, 1)
  EXPECT_EQ(ConnectivityNumber(mask, 0, 0), 1);
}

TEST(ThinToSkeleton, ATwoPixelBandLosesItsWorseRow) {
  cv::Mat mask = cv::Mat::zeros(12, 24, CV_8U);
  mask(cv::Rect(2, 5, 19, 2)).setTo(255);
  cv::Mat badness = cv::Mat::zeros(mask.size(), CV_32F);
  badness.row(6).setTo(2.0);
  badness.row(5).setTo(1.0);
  ThinToSkeleton(badness, mask);
  EXPECT_EQ(cv::countNonZero(mask.row(5)), 19);
  EXPECT_EQ(cv::countNonZero(mask.row(6)), 0);
  EXPECT_EQ(cv::countNonZero(mask), 19);
}

TEST(ThinToSkeleton, EqualsThePixelByPixelThinningOnRandomMasks) {
  cv::RNG rng(20261213);
  for (int trial = 0; trial < 40; ++trial) {
    const int rows = rng.uniform(3, 40), cols = rng.uniform(3, 40);
    cv::Mat mask(rows, cols, CV_8U);
    // Dense random masks (up to every pixel set, borders included), values other than 255 too.
    const double fill = rng.uniform(0.2, 1.0);
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        mask.at<uchar>(y, x) = rng.uniform(0.0, 1.0) < fill ? (trial % 3 == 0 ? 1 : 255) : 0;
      }
    }
    // Few badness levels, so that most comparisons are ties; negative and −0 as Canny's.
    cv::Mat badness(rows, cols, CV_32F);
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        const float level = static_cast<float>(rng.uniform(0, 5)) * 0.5f;
        badness.at<float>(y, x) = trial % 2 == 0 ? level : -level;
      }
    }
    cv::Mat expected = mask.clone();
    ReferenceThin(badness, expected);
    ThinToSkeleton(badness, mask);
    EXPECT_EQ(cv::countNonZero(mask != expected), 0) << "trial " << trial;
  }
}

TEST(ForEachSetPixel, VisitsEverySetByteInOrder) {
  cv::RNG rng(20261214);
  for (int trial = 0; trial < 200; ++trial) {
    // Lengths around and between multiples of eight, sparse to dense, any non-zero value.
    const int cols = rng.uniform(0, 41);
    const double fill = rng.uniform(0.0, 1.0);
    std::vector<uchar> row(static_cast<size_t>(cols));
    for (uchar& value : row) {
      value = rng.uniform(0.0, 1.0) < fill ? static_cast<uchar>(rng.uniform(1, 256)) : 0;
    }
    std::vector<int> expected;
    for (int x = 0; x < cols; ++x) {
      if (row[x] != 0) expected.push_back(x);
    }
    std::vector<int> visited;
    // Clearing the visited byte, as the chain coder does, changes nothing.
    ForEachSetPixel(row.data(), cols, [&](int x) {
      visited.push_back(x);
      row[static_cast<size_t>(x)] = 0;
    });
    EXPECT_EQ(visited, expected) << "trial " << trial << ", " << cols << " columns";
  }
}

}  // namespace
}  // namespace palletlab::recog
