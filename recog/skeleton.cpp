#include "recog/skeleton.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <vector>

namespace palletlab::recog {
namespace {

bool IsSet(const cv::Mat& mask, int x, int y) {
  return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uchar>(y, x) != 0;
}

// Yokoi's 8-connectivity number from the set neighbours, bit c for Freeman code c.
int ConnectivityOfNeighbours(int bits) {
  std::array<int, 8> unset{};
  for (int c = 0; c < 8; ++c) unset[c] = (bits >> c & 1) != 0 ? 0 : 1;
  int number = 0;
  for (int c = 0; c < 8; c += 2) {
    number += unset[c] - unset[c] * unset[(c + 1) % 8] * unset[(c + 2) % 8];
  }
  return number;
}

// Bits of a float that sort as unsigned integers in the float order (−0 as +0; no NaN).
std::uint32_t AscendingBits(float value) {
  const auto bits = std::bit_cast<std::uint32_t>(value + 0.0f);
  return (bits & 0x80000000u) != 0 ? ~bits : bits | 0x80000000u;
}

}  // namespace

int CountNeighbours(const cv::Mat& mask, int x, int y) {
  int count = 0;
  for (const cv::Point& step : kFreemanSteps) count += IsSet(mask, x + step.x, y + step.y);
  return count;
}

int ConnectivityNumber(const cv::Mat& mask, int x, int y) {
  // Neighbours in Freeman (cyclic) order; even codes are the 4-neighbours.
  int bits = 0;
  for (int c = 0; c < 8; ++c) {
    bits |= (IsSet(mask, x + kFreemanSteps[c].x, y + kFreemanSteps[c].y) ? 1 : 0) << c;
  }
  return ConnectivityOfNeighbours(bits);
}

void ThinToSkeleton(const cv::Mat& badness, cv::Mat& mask) {
  CV_Assert(badness.type() == CV_32F && mask.type() == CV_8U && badness.size() == mask.size());
  // Hand-written for speed (noisy images give ~25 000 candidates): the candidates are sorted as
  // 64-bit keys (badness descending, then raster order, as a stable sort of the raster-order list
  // by badness; a radix sort) and the neighbourhood is read from a zero-padded copy of the mask
  // through fixed offsets, and whether the pixel goes is looked up from it; the result is that
  // of the per-pixel functions.
  // Whether a pixel of that neighbourhood goes: isolated pixels go; end points stay so that
  // lines do not shrink; simple points (connectivity number 1) go.
  static const std::array<bool, 256> removable = [] {
    std::array<bool, 256> table{};
    for (int bits = 0; bits < 256; ++bits) {
      const int neighbours = std::popcount(static_cast<unsigned>(bits));
      table[bits] = neighbours == 0 || (neighbours >= 2 && ConnectivityOfNeighbours(bits) == 1);
    }
    return table;
  }();
  // Buffers kept between calls on one thread: fresh memory costs page faults (see edges.cpp).
  thread_local std::vector<std::uint64_t> keys, sorted;
  thread_local std::vector<int> candidates;
  thread_local cv::Mat padded;
  keys.clear();
  for (int y = 0; y < mask.rows; ++y) {
    const float* bad = badness.ptr<float>(y);
    const std::uint64_t row_index = static_cast<std::uint64_t>(y) * mask.cols;
    ForEachSetPixel(mask.ptr<uchar>(y), mask.cols, [&](int x) {
      keys.push_back(static_cast<std::uint64_t>(~AscendingBits(bad[x])) << 32 | (row_index + x));
    });
  }
  // Stable LSD radix sort on the badness bytes: the indices are already increasing. A byte that
  // all keys share (the exponent's, mostly) leaves the order as it is and is skipped.
  sorted.resize(keys.size());
  for (int shift = 32; shift < 64; shift += 8) {
    std::array<size_t, 257> start{};
    for (const std::uint64_t key : keys) ++start[(key >> shift & 0xff) + 1];
    if (!keys.empty() && start[(keys[0] >> shift & 0xff) + 1] == keys.size()) continue;
    for (int b = 0; b < 256; ++b) start[b + 1] += start[b];
    for (const std::uint64_t key : keys) sorted[start[key >> shift & 0xff]++] = key;
    keys.swap(sorted);
  }

  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  const int stride = static_cast<int>(padded.step[0]);
  std::array<int, 8> offsets{};
  for (int c = 0; c < 8; ++c) offsets[c] = kFreemanSteps[c].x + kFreemanSteps[c].y * stride;
  uchar* const origin = padded.ptr<uchar>(1) + 1;
  candidates.resize(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    const auto index = static_cast<int>(keys[i] & 0xffffffffu);
    candidates[i] = (index / mask.cols) * stride + index % mask.cols;
  }
  // A removal can make a neighbour simple, so repeat until nothing changes (two or three passes
  // on zero-crossing contours, which are at most two pixels thick).
  for (int pass = 0; pass < 8; ++pass) {
    bool changed = false;
    for (const int p : candidates) {
      uchar* const pixel = origin + p;
      if (*pixel == 0) continue;
      int bits = 0;
      for (int c = 0; c < 8; ++c) bits |= (pixel[offsets[c]] != 0) << c;
      if (removable[bits]) {
        *pixel = 0;
        changed = true;
      }
    }
    if (!changed) break;
    std::erase_if(candidates, [&](int p) { return origin[p] == 0; });
  }
  padded(cv::Rect(1, 1, mask.cols, mask.rows)).copyTo(mask);
}

}  // namespace palletlab::recog
