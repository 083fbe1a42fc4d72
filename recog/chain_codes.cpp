#include "recog/chain_codes.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "recog/skeleton.h"

namespace palletlab::recog {
namespace {

constexpr int kNoNode = -1;

struct TracedChain {
  std::vector<cv::Point> pixels;
  int first_node = kNoNode;  // node id at pixels.front(), kNoNode for closed chains
  int last_node = kNoNode;
  bool closed = false;
};

int FreemanCode(const cv::Point& step) {
  for (int c = 0; c < 8; ++c) {
    if (kFreemanSteps[c] == step) return c;
  }
  return -1;
}

int PolarityOf(const std::vector<cv::Point>& pixels, const cv::Mat& gradient) {
  if (pixels.size() < 2) return 0;
  int positive = 0, negative = 0;
  for (size_t i = 0; i < pixels.size(); ++i) {
    const cv::Point d = pixels[std::min(i + 1, pixels.size() - 1)] - pixels[i > 0 ? i - 1 : 0];
    const cv::Vec2f& g = gradient.at<cv::Vec2f>(pixels[i]);
    const float cross = static_cast<float>(d.x) * g[1] - static_cast<float>(d.y) * g[0];
    if (cross > 0) ++positive;
    if (cross < 0) ++negative;
  }
  const int total = positive + negative;
  if (total == 0) return 0;
  if (4 * positive >= 3 * total) return 1;
  if (4 * negative >= 3 * total) return -1;
  return 0;
}

// Joins b after a, where a ends and b starts in the same junction; pixels of a junction cluster
// that are not adjacent are bridged by a digital straight line.
std::vector<cv::Point> Concatenate(const std::vector<cv::Point>& a,
                                   const std::vector<cv::Point>& b) {
  std::vector<cv::Point> joined = a;
  const cv::Point gap = b.front() - a.back();
  if (gap == cv::Point(0, 0)) {
    joined.insert(joined.end(), b.begin() + 1, b.end());
    return joined;
  }
  if (std::max(std::abs(gap.x), std::abs(gap.y)) > 1) {
    cv::LineIterator bridge(a.back(), b.front(), 8);
    ++bridge;
    for (int i = 1; i + 1 < bridge.count; ++i, ++bridge) joined.push_back(bridge.pos());
  }
  joined.insert(joined.end(), b.begin(), b.end());
  return joined;
}

// Scratch images of TraceMask, kept between its calls on one thread (a fresh 1 MB image costs
// page faults, see edges.cpp): node ids (kNoNode off the nodes) and visited flags, reset after
// each call (`clean` is false while a call runs, so that one left by an exception is redone).
struct TraceScratch {
  cv::Mat node;     // CV_32S
  cv::Mat visited;  // CV_8U
  bool clean = false;
  std::vector<cv::Point> set_pixels;
};

// The threshold masks of ExtractChains and the scratch of TraceMask, per thread.
struct ChainScratch {
  cv::Mat mask, weak_mask;  // CV_8U
  TraceScratch trace;
};

ChainScratch& ThreadChainScratch() {
  thread_local ChainScratch scratch;
  return scratch;
}

// out[x] = 255 where strength[x] > t and on[x] != 0, else 0, for x < cols; 16 pixels at a time
// with OpenCV's universal intrinsics (a branch per pixel was most of the masking time).
void ThresholdRow(const float* strength, const uchar* on, float t, int cols, uchar* out) {
  int x = 0;
#if CV_SIMD128
  const cv::v_float32x4 threshold = cv::v_setall_f32(t);
  const cv::v_uint8x16 zero = cv::v_setzero_u8();
  const auto four = [&](int at) {
    return cv::v_reinterpret_as_s32(cv::v_load(strength + at) > threshold);
  };
  for (; x + 16 <= cols; x += 16) {
    const cv::v_int16x8 low = cv::v_pack(four(x), four(x + 4));
    const cv::v_int16x8 high = cv::v_pack(four(x + 8), four(x + 12));
    const cv::v_uint8x16 above = cv::v_reinterpret_as_u8(cv::v_pack(low, high));
    cv::v_store(out + x, above & ~(cv::v_load(on + x) == zero));
  }
#endif
  for (; x < cols; ++x) out[x] = strength[x] > t && on[x] != 0 ? 255 : 0;
}

// Traces `mask` (modified) into chains between nodes, drops those failing min_pixels or `t2`,
// and joins chains at junctions left with two (see ExtractChains).
std::vector<TracedChain> TraceMask(
    cv::Mat& mask, const EdgeMap& edges, double t2, int min_pixels, TraceScratch& scratch) {
  const cv::Size size = edges.strength.size();

  // Nodes: end points (one neighbour) and junction pixels (three or more), the latter grouped
  // into 8-connected clusters so that a junction a few pixels wide is one node.
  if (scratch.node.size() != size || !scratch.clean) {
    scratch.node.create(size, CV_32S);
    scratch.node.setTo(cv::Scalar(kNoNode));
    scratch.visited.create(size, CV_8U);
    scratch.visited.setTo(cv::Scalar(0));
  }
  scratch.clean = false;
  cv::Mat& node = scratch.node;
  int node_count = 0;
  std::vector<cv::Point> node_pixels;
  // The pixels left set, in raster order (the mask does not change after this scan).
  std::vector<cv::Point>& set_pixels = scratch.set_pixels;
  set_pixels.clear();
  // Row pointers, and the 8 neighbours read directly off the image border (CountNeighbours
  // there): this scan of the whole image is most of the time on images with few edges.
  const auto row_step = static_cast<std::ptrdiff_t>(mask.step[0]);
  for (int y = 0; y < size.height; ++y) {
    uchar* row = mask.ptr<uchar>(y);
    int* node_row = node.ptr<int>(y);
    const bool inner_row = y > 0 && y + 1 < size.height;
    ForEachSetPixel(row, size.width, [&](int x) {
      int neighbours = 0;
      if (inner_row && x > 0 && x + 1 < size.width) {
        const uchar* above = row + x - row_step;
        const uchar* below = row + x + row_step;
        neighbours = (above[-1] != 0) + (above[0] != 0) + (above[1] != 0) + (row[x - 1] != 0) +
                     (row[x + 1] != 0) + (below[-1] != 0) + (below[0] != 0) + (below[1] != 0);
      } else {
        neighbours = CountNeighbours(mask, x, y);
      }
      if (neighbours == 0) {
        row[x] = 0;
        return;
      }
      set_pixels.emplace_back(x, y);
      if (neighbours != 2) {
        node_pixels.emplace_back(x, y);
        node_row[x] = neighbours == 1 ? node_count++ : -2;  // -2: junction, unlabelled
      }
    });
  }
  for (const cv::Point& seed : node_pixels) {
    if (node.at<int>(seed) != -2) continue;
    const int id = node_count++;
    std::vector<cv::Point> stack = {seed};
    node.at<int>(seed) = id;
    while (!stack.empty()) {
      const cv::Point p = stack.back();
      stack.pop_back();
      for (const cv::Point& step : kFreemanSteps) {
        const cv::Point q = p + step;
        if (q.x < 0 || q.y < 0 || q.x >= size.width || q.y >= size.height) continue;
        if (node.at<int>(q) == -2) {
          node.at<int>(q) = id;
          stack.push_back(q);
        }
      }
    }
  }

  const auto inside = [&](const cv::Point& p) {
    return p.x >= 0 && p.y >= 0 && p.x < size.width && p.y < size.height;
  };
  cv::Mat& visited = scratch.visited;
  std::vector<TracedChain> traced;
  // Offsets of the Freeman neighbours in each image, for pixels off the image border.
  std::array<std::ptrdiff_t, 8> mask_offsets{}, node_offsets{}, visited_offsets{};
  for (int c = 0; c < 8; ++c) {
    mask_offsets[c] = kFreemanSteps[c].x + kFreemanSteps[c].y * static_cast<int>(mask.step[0]);
    node_offsets[c] = kFreemanSteps[c].x + kFreemanSteps[c].y * static_cast<int>(node.step1());
    visited_offsets[c] =
        kFreemanSteps[c].x + kFreemanSteps[c].y * static_cast<int>(visited.step[0]);
  }
  // Follows the unique continuation of non-node pixels from `path` until a node or a dead end.
  const auto follow = [&](std::vector<cv::Point>& path) {
    while (true) {
      const cv::Point current = path.back();
      const cv::Point previous = path[path.size() - 2];
      bool advanced = false;
      if (current.x > 0 && current.y > 0 && current.x + 1 < size.width &&
          current.y + 1 < size.height) {
        // Every neighbour is inside: read them through fixed offsets (the same tests in the
        // same order as below).
        const uchar* m = mask.ptr<uchar>(current.y) + current.x;
        const int* n = node.ptr<int>(current.y) + current.x;
        uchar* v = visited.ptr<uchar>(current.y) + current.x;
        for (int c = 0; c < 8; ++c) {
          const cv::Point q = current + kFreemanSteps[c];
          if (q == previous || m[mask_offsets[c]] == 0) continue;
          if (n[node_offsets[c]] != kNoNode) {
            path.push_back(q);
            return;
          }
          if (v[visited_offsets[c]] != 0) continue;
          v[visited_offsets[c]] = 1;
          path.push_back(q);
          advanced = true;
          break;
        }
        if (!advanced) return;
        continue;
      }
      for (const cv::Point& step : kFreemanSteps) {
        const cv::Point q = current + step;
        if (!inside(q) || q == previous || mask.at<uchar>(q) == 0) continue;
        if (node.at<int>(q) != kNoNode) {
          path.push_back(q);
          return;
        }
        if (visited.at<uchar>(q) != 0) continue;
        visited.at<uchar>(q) = 1;
        path.push_back(q);
        advanced = true;
        break;
      }
      if (!advanced) return;
    }
  };
  for (const cv::Point& start : node_pixels) {
    for (const cv::Point& step : kFreemanSteps) {
      const cv::Point q = start + step;
      if (!inside(q) || mask.at<uchar>(q) == 0 || node.at<int>(q) != kNoNode ||
          visited.at<uchar>(q) != 0) {
        continue;
      }
      visited.at<uchar>(q) = 1;
      TracedChain chain;
      chain.pixels = {start, q};
      follow(chain.pixels);
      chain.first_node = node.at<int>(start);
      chain.last_node = node.at<int>(chain.pixels.back());
      traced.push_back(std::move(chain));
    }
  }
  // What is left are loops without nodes.
  for (const cv::Point& pixel : set_pixels) {
    const int x = pixel.x;
    const int y = pixel.y;
    if (visited.at<uchar>(y, x) != 0 || node.at<int>(y, x) != kNoNode) continue;
    visited.at<uchar>(y, x) = 1;
    TracedChain chain;
    chain.pixels = {cv::Point(x, y)};
    for (const cv::Point& step : kFreemanSteps) {
      const cv::Point q = cv::Point(x, y) + step;
      if (inside(q) && mask.at<uchar>(q) != 0 && visited.at<uchar>(q) == 0) {
        visited.at<uchar>(q) = 1;
        chain.pixels.push_back(q);
        break;
      }
    }
    if (chain.pixels.size() < 2) continue;
    follow(chain.pixels);
    chain.closed = true;
    traced.push_back(std::move(chain));
  }

  // T2: drop chains too weak as a whole (eq. 11).
  const auto strength_sum = [&](const std::vector<cv::Point>& pixels) {
    double sum = 0.0;
    for (const cv::Point& p : pixels) sum += edges.strength.at<float>(p);
    return sum;
  };
  std::erase_if(traced, [&](const TracedChain& chain) {
    return static_cast<int>(chain.pixels.size()) < min_pixels || !(strength_sum(chain.pixels) > t2);
  });

  // A junction left with exactly two chains (its spur was too weak) is no junction any more:
  // join the two, so that an edge is not split by noise.
  bool joined = true;
  while (joined) {
    joined = false;
    std::vector<std::vector<std::pair<int, bool>>> incident(node_count);  // (chain, at its end)
    for (int i = 0; i < static_cast<int>(traced.size()); ++i) {
      if (traced[i].closed) continue;
      incident[traced[i].first_node].emplace_back(i, false);
      incident[traced[i].last_node].emplace_back(i, true);
    }
    for (int id = 0; id < node_count && !joined; ++id) {
      if (incident[id].size() != 2) continue;
      auto [a, a_at_end] = incident[id][0];
      auto [b, b_at_end] = incident[id][1];
      if (a == b) {  // a loop through a former junction
        std::vector<cv::Point>& loop = traced[a].pixels;
        const cv::Point gap = loop.back() - loop.front();
        if (gap == cv::Point(0, 0)) {
          loop.pop_back();
        } else if (std::max(std::abs(gap.x), std::abs(gap.y)) > 1) {
          loop = Concatenate(loop, {loop.front()});
          loop.pop_back();
        }
        traced[a].closed = true;
        joined = true;
        break;
      }
      TracedChain& first = traced[a];
      TracedChain& second = traced[b];
      if (!a_at_end) {
        std::reverse(first.pixels.begin(), first.pixels.end());
        std::swap(first.first_node, first.last_node);
      }
      if (b_at_end) {
        std::reverse(second.pixels.begin(), second.pixels.end());
        std::swap(second.first_node, second.last_node);
      }
      first.pixels = Concatenate(first.pixels, second.pixels);
      first.last_node = second.last_node;
      traced.erase(traced.begin() + b);
      joined = true;
    }
  }

  // Only node pixels hold a node id (junction clusters are labelled over node pixels).
  for (const cv::Point& p : node_pixels) node.at<int>(p) = kNoNode;
  visited.setTo(0);
  scratch.clean = true;
  return traced;
}

}  // namespace

void ChainOptions::Check() const {
  if (!(t1 >= 0.0)) throw std::invalid_argument("ChainOptions.t1 must be >= 0");
  if (!(t2 >= 0.0)) throw std::invalid_argument("ChainOptions.t2 must be >= 0");
  if (min_pixels < 2) throw std::invalid_argument("ChainOptions.min_pixels must be >= 2");
  if (!(weak_t1 < 0.0 || weak_t1 <= t1)) {
    throw std::invalid_argument("ChainOptions.weak_t1 must be < 0 (off) or in [0, t1]");
  }
  if (!(weak_t2 >= 0.0 && weak_t2 <= t2)) {
    throw std::invalid_argument("ChainOptions.weak_t2 must be in [0, t2]");
  }
}

std::string FreemanString(const std::vector<cv::Point>& pixels) {
  std::string codes;
  codes.reserve(pixels.size());
  for (size_t i = 1; i < pixels.size(); ++i) {
    const int code = FreemanCode(pixels[i] - pixels[i - 1]);
    if (code < 0) throw std::invalid_argument("FreemanString: pixels are not 8-connected");
    codes.push_back(static_cast<char>('0' + code));
  }
  return codes;
}

std::vector<Chain> ExtractChains(const ChainOptions& options, const EdgeMap& edges) {
  options.Check();
  if (edges.strength.empty() || edges.strength.type() != CV_32F || edges.skeleton.type() != CV_8U ||
      edges.skeleton.size() != edges.strength.size() ||
      edges.gradient.size() != edges.strength.size()) {
    throw std::invalid_argument(
        "ExtractChains: edge map is empty, its images disagree in size, or strength is not CV_32F "
        "or skeleton not CV_8U");
  }
  // The thresholded skeletons in one pass into kept memory, as
  // (edges.strength > t) & (edges.skeleton != 0) (cv::compare rounds t to float).
  ChainScratch& scratch = ThreadChainScratch();
  const bool hysteresis = options.weak_t1 >= 0.0;
  cv::Mat& mask = scratch.mask;
  cv::Mat& weak_mask = scratch.weak_mask;
  mask.create(edges.strength.size(), CV_8U);
  if (hysteresis) weak_mask.create(edges.strength.size(), CV_8U);
  for (int y = 0; y < mask.rows; ++y) {
    const float* strength = edges.strength.ptr<float>(y);
    const uchar* on = edges.skeleton.ptr<uchar>(y);
    ThresholdRow(strength, on, static_cast<float>(options.t1), mask.cols, mask.ptr<uchar>(y));
    if (hysteresis) {
      ThresholdRow(
          strength, on, static_cast<float>(options.weak_t1), mask.cols, weak_mask.ptr<uchar>(y));
    }
  }
  std::vector<TracedChain> traced =
      TraceMask(mask, edges, options.t2, options.min_pixels, scratch.trace);
  const size_t strong_count = traced.size();
  if (options.weak_t1 >= 0.0) {
    // Hysteresis: the skeleton pixels above weak_t1 that no strong chain holds, traced into
    // chains of their own and kept (flagged weak) when their sum exceeds weak_t2.
    for (const TracedChain& chain : traced) {
      for (const cv::Point& p : chain.pixels) weak_mask.at<uchar>(p) = 0;
    }
    std::vector<TracedChain> weak =
        TraceMask(weak_mask, edges, options.weak_t2, options.min_pixels, scratch.trace);
    traced.insert(
        traced.end(), std::make_move_iterator(weak.begin()), std::make_move_iterator(weak.end()));
  }
  const auto strength_sum = [&](const std::vector<cv::Point>& pixels) {
    double sum = 0.0;
    for (const cv::Point& p : pixels) sum += edges.strength.at<float>(p);
    return sum;
  };
  std::vector<Chain> chains;
  chains.reserve(traced.size());
  for (size_t i = 0; i < traced.size(); ++i) {
    TracedChain& t = traced[i];
    Chain chain;
    chain.weak = i >= strong_count;
    chain.pixels = std::move(t.pixels);
    chain.closed = t.closed;
    chain.freeman = FreemanString(chain.pixels);
    chain.strength_sum = strength_sum(chain.pixels);
    chain.polarity = PolarityOf(chain.pixels, edges.gradient);
    chains.push_back(std::move(chain));
  }
  return chains;
}

std::ostream& operator<<(std::ostream& os, const Chain& chain) {
  os << "Chain{" << chain.pixels.size() << " px";
  if (!chain.pixels.empty()) {
    os << " from (" << chain.pixels.front().x << ", " << chain.pixels.front().y << ") to ("
       << chain.pixels.back().x << ", " << chain.pixels.back().y << ")";
  }
  return os << ", sum " << chain.strength_sum << ", polarity " << chain.polarity
            << (chain.closed ? ", closed" : "") << (chain.weak ? ", weak" : "") << "}";
}

}  // namespace palletlab::recog
