// One-pixel-thick skeletons of binary edge masks and their 8-neighbourhood topology, shared by
// the edge detector (step (4) of thesis §4.2.2, "one Hilditch skeleton iteration") and the chain
// coder (§4.3.1, end points and junctions).
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>

namespace palletlab::recog {

// The 8 neighbour offsets in Freeman order: code c steps by kFreemanSteps[c]; 0 = +x, then
// counter-clockwise on screen (2 = −y, up), as OpenCV's chain codes.
inline const std::array<cv::Point, 8> kFreemanSteps = {cv::Point(1, 0),
                                                       cv::Point(1, -1),
                                                       cv::Point(0, -1),
                                                       cv::Point(-1, -1),
                                                       cv::Point(-1, 0),
                                                       cv::Point(-1, 1),
                                                       cv::Point(0, 1),
                                                       cv::Point(1, 1)};

// Calls visit(x) for every x < cols with row[x] != 0, in increasing x, reading the row eight
// bytes at a time: edge masks are sparse, and a test and branch per pixel was most of a scan.
// The bytes are read before the visits of their group of eight, so visit(x) may change row[x]
// but not the bytes after it.
template <typename Visit>
void ForEachSetPixel(const uchar* row, int cols, Visit&& visit) {
  int x = 0;
  for (; x + 8 <= cols; x += 8) {
    std::uint64_t word;
    std::memcpy(&word, row + x, sizeof(word));
    while (word != 0) {
      // Byte order: little-endian, x86 (the only target); the lowest set byte is the first pixel.
      const int byte = std::countr_zero(word) >> 3;
      visit(x + byte);
      word &= ~(std::uint64_t{0xff} << (8 * byte));
    }
  }
  for (; x < cols; ++x) {
    if (row[x] != 0) visit(x);
  }
}

// Number of set 8-neighbours of (x, y) in a CV_8U mask (outside the image counts as unset).
int CountNeighbours(const cv::Mat& mask, int x, int y);

// Yokoi's 8-connectivity number of (x, y): the number of 8-connected groups the set neighbours
// form once (x, y) is removed (1 for a simple point, 2 inside a line, ≥ 3 at a junction).
int ConnectivityNumber(const cv::Mat& mask, int x, int y);

// Thins a CV_8U mask (0 / 255) of edge candidates, at most a few pixels thick, to an 8-connected
// one-pixel-thick skeleton by removing simple points that are not end points, worst first by
// `badness` (CV_32F, same size): of two parallel candidate pixels, the worse one goes.
void ThinToSkeleton(const cv::Mat& badness, cv::Mat& mask);

}  // namespace palletlab::recog
