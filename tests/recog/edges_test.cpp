#include "recog/edges.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "recog/skeleton.h"
#include "tests/recog/drawn_images.h"

namespace palletlab::recog {
namespace {

using testing::DrawnImage;

struct LocationErrors {
  int count = 0;
  double median_px = 0.0;
  double max_px = 0.0;
};

// Distances of the sub-pixel edge locations to the line through `point` along `direction`, for
// skeleton pixels with strength above 2 grey levels at least `margin` from the image border.
LocationErrors MeasureAgainstLine(const EdgeMap& edges,
                                  const Eigen::Vector2d& point,
                                  const Eigen::Vector2d& direction,
                                  int margin) {
  const Eigen::Vector2d normal(-direction.y(), direction.x());
  std::vector<double> errors;
  for (int y = margin; y < edges.strength.rows - margin; ++y) {
    for (int x = margin; x < edges.strength.cols - margin; ++x) {
      if (edges.strength.at<float>(y, x) <= 2.0f) continue;
      const cv::Vec2f offset = edges.subpixel_offset.at<cv::Vec2f>(y, x);
      const Eigen::Vector2d located(x + offset[0], y + offset[1]);
      errors.push_back(std::abs(normal.dot(located - point)));
    }
  }
  LocationErrors result;
  result.count = static_cast<int>(errors.size());
  if (errors.empty()) return result;
  std::sort(errors.begin(), errors.end());
  result.median_px = errors[errors.size() / 2];
  result.max_px = errors.back();
  return result;
}

cv::Mat StepImage(const Eigen::Vector2d& point, double angle_rad, double noise, unsigned seed) {
  DrawnImage drawn(96, 96, 60);
  const Eigen::Vector2d d(std::cos(angle_rad), std::sin(angle_rad));
  const Eigen::Vector2d n(-d.y(), d.x());
  drawn.FillPolygon(
      {point - 500 * d, point + 500 * d, point + 500 * d + 500 * n, point - 500 * d + 500 * n},
      180);
  return drawn.Finish(1.0, noise, seed);
}

TEST(DetectEdges, LocatesBlurredStepWithinAThirdOfAPixel) {
  for (const double angle_deg : {90.0, 0.0, 20.0, 45.0, 71.0}) {
    const Eigen::Vector2d point(47.3, 48.6);
    const double angle = angle_deg * M_PI / 180.0;
    const cv::Mat image = StepImage(point, angle, 2.0, 11);
    const EdgeMap edges = DetectEdges(EdgeOptions{}, image);
    const LocationErrors errors =
        MeasureAgainstLine(edges, point, Eigen::Vector2d(std::cos(angle), std::sin(angle)), 8);
    SCOPED_TRACE("edge at " + std::to_string(angle_deg) + " deg");
    EXPECT_GT(errors.count, 70);
    EXPECT_LE(errors.max_px, 0.3) << "median " << errors.median_px;
    EXPECT_LE(errors.median_px, 0.1);
  }
}

TEST(DetectEdges, SkeletonIsOnePixelThickAndStrengthOnlyOnIt) {
  const cv::Mat image = StepImage({40.2, 50.0}, 0.3, 2.0, 5);
  const EdgeMap edges = DetectEdges(EdgeOptions{}, image);
  ASSERT_EQ(edges.strength.type(), CV_32F);
  ASSERT_EQ(edges.subpixel_offset.type(), CV_32FC2);
  ASSERT_EQ(edges.gradient.type(), CV_32FC2);
  int thick = 0;
  for (int y = 1; y + 1 < image.rows; ++y) {
    for (int x = 1; x + 1 < image.cols; ++x) {
      const bool on = edges.skeleton.at<uchar>(y, x) != 0;
      if (!on) {
        EXPECT_EQ(edges.strength.at<float>(y, x), 0.0f);
      }
      // A 2×2 block of edge pixels means the edge is thicker than one pixel (noise crossings
      // in flat areas may form knots; they are weak and fall under T1).
      const auto strong = [&](int u, int v) { return edges.strength.at<float>(v, u) > 2.0f; };
      if (strong(x, y) && strong(x + 1, y) && strong(x, y + 1) && strong(x + 1, y + 1)) {
        ++thick;
      }
    }
  }
  EXPECT_EQ(thick, 0);
}

TEST(DetectEdges, CannyOptionLocatesStepToo) {
  for (const double angle_deg : {90.0, 20.0, 45.0}) {
    const Eigen::Vector2d point(47.3, 48.6);
    const double angle = angle_deg * M_PI / 180.0;
    const cv::Mat image = StepImage(point, angle, 2.0, 13);
    const EdgeMap edges = DetectEdges(EdgeOptions{.method = EdgeMethod::kCanny}, image);
    const LocationErrors errors =
        MeasureAgainstLine(edges, point, Eigen::Vector2d(std::cos(angle), std::sin(angle)), 8);
    SCOPED_TRACE("edge at " + std::to_string(angle_deg) + " deg");
    EXPECT_GT(errors.count, 70);
    EXPECT_LE(errors.max_px, 0.3) << "median " << errors.median_px;
  }
}

TEST(DetectEdges, RejectsBadInput) {
  EXPECT_THROW(DetectEdges(EdgeOptions{}, cv::Mat()), std::invalid_argument);
  EXPECT_THROW(DetectEdges(EdgeOptions{}, cv::Mat(10, 10, CV_32F)), std::invalid_argument);
  EXPECT_THROW(DetectEdges(EdgeOptions{.sigma_px = 0.0}, cv::Mat(10, 10, CV_8U)),
               std::invalid_argument);
  EXPECT_THROW(DetectEdges(EdgeOptions{.structuring_element_px = 4}, cv::Mat(10, 10, CV_8U)),
               std::invalid_argument);
}

// "" when `got` and `want` have the same size, type and bytes (so +0 and −0, or two NaNs of
// different payload, differ); otherwise where and how they first differ.
std::string Difference(const std::string& name, const cv::Mat& got, const cv::Mat& want) {
  std::ostringstream out;
  if (got.size() != want.size() || got.type() != want.type()) {
    out << name << ": " << got.size() << " type " << got.type() << ", want " << want.size()
        << " type " << want.type();
    return out.str();
  }
  const size_t bytes = got.elemSize();
  for (int y = 0; y < got.rows; ++y) {
    for (int x = 0; x < got.cols; ++x) {
      if (std::memcmp(got.ptr(y, x), want.ptr(y, x), bytes) == 0) continue;
      out << name << " differs first at (x " << x << ", y " << y << ") of " << got.size() << ": ";
      if (got.depth() == CV_8U) {
        out << int{got.at<uchar>(y, x)} << ", want " << int{want.at<uchar>(y, x)};
      } else {
        for (int c = 0; c < got.channels(); ++c) {
          out << (c > 0 ? " " : "") << got.ptr<float>(y, x)[c];
        }
        out << ", want";
        for (int c = 0; c < want.channels(); ++c) out << " " << want.ptr<float>(y, x)[c];
      }
      return out.str();
    }
  }
  return "";
}

void ExpectIdentical(const EdgeMap& got, const EdgeMap& want) {
  EXPECT_EQ(Difference("strength", got.strength, want.strength), "");
  EXPECT_EQ(Difference("skeleton", got.skeleton, want.skeleton), "");
  EXPECT_EQ(Difference("subpixel_offset", got.subpixel_offset, want.subpixel_offset), "");
  EXPECT_EQ(Difference("gradient", got.gradient, want.gradient), "");
  EXPECT_EQ(got.sigma_px, want.sigma_px);
  EXPECT_EQ(got.noise_grey, want.noise_grey);
}

// `edges` with every image deep-copied (clone), so that nothing else can write into the copy.
EdgeMap DeepCopy(const EdgeMap& edges) {
  EdgeMap copy = edges;
  copy.strength = edges.strength.clone();
  copy.skeleton = edges.skeleton.clone();
  copy.subpixel_offset = edges.subpixel_offset.clone();
  copy.gradient = edges.gradient.clone();
  return copy;
}

// Where the four output images' pixels are: strength, skeleton, subpixel_offset, gradient.
std::array<const uchar*, 4> MemoryOf(const EdgeMap& edges) {
  return {
      edges.strength.data, edges.skeleton.data, edges.subpixel_offset.data, edges.gradient.data};
}

// DetectEdges on a thread of its own, which starts with no scratch memory: the result is
// computed in fresh buffers, whatever the calling thread ran before.
EdgeMap DetectOnNewThread(const EdgeOptions& options, const cv::Mat& image) {
  EdgeMap edges;
  std::thread([&] { edges = DetectEdges(options, image); }).join();
  return edges;
}

// A quadrangle and an ellipse, placed by `shift` (pixels), on a `width` × `height` image.
cv::Mat ShapesImage(int width, int height, double shift, unsigned seed) {
  DrawnImage drawn(width, height, 70);
  drawn.FillPolygon({{8.3 + shift, 6.1}, {30.7 + shift, 9.6}, {27.2, 30.4 + shift}, {5.5, 26.9}},
                    190);
  drawn.FillEllipse({width - 14.2 - shift, height - 12.6}, {8.3, 5.1}, 0.4 + shift / 10, 30);
  return drawn.Finish(0.8, 2.0, seed);
}

int CountSetNotIn(const cv::Mat& mask, const cv::Mat& other) {
  int count = 0;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      count += mask.at<uchar>(y, x) != 0 && other.at<uchar>(y, x) == 0 ? 1 : 0;
    }
  }
  return count;
}

// DetectEdges reuses its output memory on a thread once the caller has dropped the result; a
// result the caller still holds, whole or in part, must not change when the thread calls again.
TEST(DetectEdges, HeldResultIsNotChangedByLaterCalls) {
  const EdgeOptions options;
  const cv::Mat image = ShapesImage(64, 48, 0.0, 1);
  const cv::Mat other_content = ShapesImage(64, 48, 9.0, 2);  // same size: the memory could fit
  const cv::Mat other_size = ShapesImage(80, 56, 4.0, 3);
  for (const cv::Mat& next : {other_content, other_size}) {
    SCOPED_TRACE("next image " + std::to_string(next.cols) + " x " + std::to_string(next.rows));
    const EdgeMap held = DetectEdges(options, image);
    const EdgeMap copy = DeepCopy(held);
    const EdgeMap second = DetectEdges(options, next);
    ExpectIdentical(held, copy);
    for (int k = 0; k < 4; ++k) EXPECT_NE(MemoryOf(second)[k], MemoryOf(held)[k]) << "output " << k;
    // A third call, while both earlier results are held.
    { const EdgeMap third = DetectEdges(options, other_content); }
    ExpectIdentical(held, copy);
  }
  // Holding one image of a result holds that image only; each is checked on its own.
  const EdgeMap full = DeepCopy(DetectEdges(options, image));
  const cv::Mat skeleton = DetectEdges(options, image).skeleton;
  const cv::Mat offset = DetectEdges(options, image).subpixel_offset;
  const cv::Mat gradient = DetectEdges(options, image).gradient;
  const cv::Mat strength = DetectEdges(options, image).strength;
  const cv::Rect part(10, 5, 30, 20);  // a ROI holds the whole image's memory too
  const cv::Mat strength_part = DetectEdges(options, image).strength(part);
  DetectEdges(options, other_content);
  DetectEdges(options, other_content);
  EXPECT_EQ(Difference("strength", strength, full.strength), "");
  EXPECT_EQ(Difference("skeleton", skeleton, full.skeleton), "");
  EXPECT_EQ(Difference("subpixel_offset", offset, full.subpixel_offset), "");
  EXPECT_EQ(Difference("gradient", gradient, full.gradient), "");
  EXPECT_EQ(Difference("strength ROI", strength_part, full.strength(part)), "");
}

// Once the caller has dropped a result, the next call on the thread writes into its memory; no
// value of the earlier image may survive there (a skeleton pixel, a strength or an offset that
// the new image does not have).
TEST(DetectEdges, ReusedMemoryCarriesNothingOver) {
  const EdgeOptions options;
  const cv::Mat image = ShapesImage(64, 48, 0.0, 1);
  const cv::Mat other = ShapesImage(64, 48, 9.0, 2);
  const EdgeMap want = DetectOnNewThread(options, image);
  const EdgeMap other_want = DetectOnNewThread(options, other);
  // The other image has skeleton pixels (and so strengths and offsets) where this one has none.
  ASSERT_GT(CountSetNotIn(other_want.skeleton, want.skeleton), 20);
  ASSERT_GT(CountSetNotIn(want.skeleton, other_want.skeleton), 20);

  std::array<const uchar*, 4> memory{};
  {
    const EdgeMap first = DetectEdges(options, image);
    ExpectIdentical(first, want);
    memory = MemoryOf(first);
  }
  for (int round = 0; round < 2; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    {
      const EdgeMap between = DetectEdges(options, other);
      // Reused (the thread's cached outputs keep their blocks at an unchanged size, whatever the
      // allocator): else this tests nothing.
      ASSERT_EQ(MemoryOf(between), memory);
      ExpectIdentical(between, other_want);
    }
    const EdgeMap again = DetectEdges(options, image);
    ASSERT_EQ(MemoryOf(again), memory);
    ExpectIdentical(again, want);
  }
}

// Results at changing sizes equal fresh ones. Each change of size frees and allocates the
// outputs (cv::Mat::create); whether the heap hands the same block back depends on the allocator
// (never under AddressSanitizer's quarantine), so no reuse is asserted here.
TEST(DetectEdges, EqualsFreshResultsAcrossSizes) {
  const EdgeOptions options;
  const std::array<cv::Mat, 3> images = {
      ShapesImage(96, 80, 5.0, 4), ShapesImage(64, 48, 0.0, 1), ShapesImage(40, 36, 2.0, 5)};
  std::vector<EdgeMap> want;
  for (const cv::Mat& image : images) want.push_back(DetectOnNewThread(options, image));
  // Larger then smaller, smaller then larger, and back.
  for (const int i : {0, 1, 2, 1, 0, 2, 0}) {
    SCOPED_TRACE("image " + std::to_string(i));
    const EdgeMap edges = DetectEdges(options, images[i]);
    ExpectIdentical(edges, want[i]);
  }
}

// A result stays valid after the thread that computed it has ended (its scratch memory is
// freed), and threads that run DetectEdges at the same time do not disturb each other. Not
// covered: a result dropped on one thread while the thread that made it calls again (the atomic
// reference-count read in ReusedOutput); a race there would need ThreadSanitizer to show.
TEST(DetectEdges, ResultsMayBePassedBetweenThreads) {
  const EdgeOptions options;
  constexpr int kThreads = 3;
  std::array<cv::Mat, kThreads> images;
  std::array<EdgeMap, kThreads> want;
  for (int i = 0; i < kThreads; ++i) {
    images[i] = ShapesImage(64 + 8 * i, 48, 3.0 * i, 10 + i);
    want[i] = DeepCopy(DetectEdges(options, images[i]));
  }
  std::array<std::vector<EdgeMap>, kThreads> results;
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      for (int round = 0; round < 4; ++round) {
        // Keep every other result, drop the rest (their memory is reused by the next call).
        EdgeMap edges = DetectEdges(options, images[(i + round) % kThreads]);
        if (round % 2 == 0) results[i].push_back(std::move(edges));
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int i = 0; i < kThreads; ++i) {
    ASSERT_EQ(results[i].size(), 2u);
    for (int kept = 0; kept < 2; ++kept) {
      SCOPED_TRACE("thread " + std::to_string(i) + ", kept " + std::to_string(kept));
      ExpectIdentical(results[i][kept], want[(i + 2 * kept) % kThreads]);
    }
  }
}

// The thesis method of DetectEdges pixel by pixel, with no SIMD: the smoothing, min/max filters,
// gradient and thinning are the same OpenCV and recog calls; the per-pixel steps of edges.cpp
// (Lee strength, nonlinear Laplacian, zero crossings, strength mask, sub-pixel offset) are
// written out again here from their definitions, in the same float arithmetic.
EdgeMap DetectThesisPixelByPixel(const EdgeOptions& options, const cv::Mat& image) {
  cv::Mat smoothed;
  image.convertTo(smoothed, CV_32F);
  cv::GaussianBlur(
      smoothed, smoothed, cv::Size(0, 0), options.sigma_px, options.sigma_px, cv::BORDER_REPLICATE);
  const cv::Mat element = cv::getStructuringElement(
      cv::MORPH_RECT, cv::Size(options.structuring_element_px, options.structuring_element_px));
  cv::Mat dilated, eroded;
  cv::dilate(smoothed, dilated, element, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::erode(smoothed, eroded, element, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  const int rows = image.rows;
  const int cols = image.cols;
  cv::Mat lee(rows, cols, CV_32F), nll(rows, cols, CV_32F), badness(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const float s = smoothed.at<float>(y, x);
      const float d = dilated.at<float>(y, x);
      const float e = eroded.at<float>(y, x);
      lee.at<float>(y, x) = std::min(d - s, s - e);
      nll.at<float>(y, x) = (d + e) - 2.0f * s;
      badness.at<float>(y, x) = std::abs(nll.at<float>(y, x));
    }
  }
  // A zero crossing marks, of two 4-neighbours of opposite sign, the one of smaller magnitude
  // (the left or upper one on equal magnitudes), and a zero between two opposite neighbours.
  const auto value = [&](int x, int y) { return nll.at<float>(y, x); };
  const auto inside = [&](int x, int y) { return x >= 0 && x < cols && y >= 0 && y < rows; };
  const auto marked_by = [&](int x, int y, int u, int v) {
    if (!inside(u, v)) return false;
    const float a = value(x, y);
    const float b = value(u, v);
    if (!((a > 0 && b < 0) || (a < 0 && b > 0))) return false;
    const bool left_or_upper = u > x || v > y;
    return std::abs(a) < std::abs(b) || (left_or_upper && std::abs(a) == std::abs(b));
  };
  const auto between_opposites = [&](int x, int y, int dx, int dy) {
    return inside(x - dx, y - dy) && inside(x + dx, y + dy) &&
           value(x - dx, y - dy) * value(x + dx, y + dy) < 0;
  };
  const auto min_strength = static_cast<float>(options.min_strength);
  cv::Mat skeleton(rows, cols, CV_8U);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const bool crossing =
          marked_by(x, y, x + 1, y) || marked_by(x, y, x - 1, y) || marked_by(x, y, x, y + 1) ||
          marked_by(x, y, x, y - 1) ||
          (value(x, y) == 0.0f && (between_opposites(x, y, 1, 0) || between_opposites(x, y, 0, 1)));
      skeleton.at<uchar>(y, x) = crossing && lee.at<float>(y, x) > min_strength ? 255 : 0;
    }
  }
  ThinToSkeleton(badness, skeleton);

  EdgeMap edges;
  edges.skeleton = skeleton;
  edges.sigma_px = options.sigma_px;
  cv::Mat gx, gy;
  cv::Sobel(smoothed, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  const std::array<cv::Mat, 2> parts = {gx, gy};
  cv::merge(parts.data(), parts.size(), edges.gradient);
  edges.strength = cv::Mat::zeros(rows, cols, CV_32F);
  edges.subpixel_offset = cv::Mat::zeros(rows, cols, CV_32FC2);
  // Bilinear, pixel centres at integers, clamped to the image.
  const auto sample = [&](float x, float y) {
    x = std::clamp(x, 0.0f, static_cast<float>(cols - 1));
    y = std::clamp(y, 0.0f, static_cast<float>(rows - 1));
    const int x0 = std::max(0, std::min(static_cast<int>(x), cols - 2));
    const int y0 = std::max(0, std::min(static_cast<int>(y), rows - 2));
    const int x1 = std::min(x0 + 1, cols - 1);
    const int y1 = std::min(y0 + 1, rows - 1);
    const float fx = x - static_cast<float>(x0);
    const float fy = y - static_cast<float>(y0);
    const float top = (1 - fx) * value(x0, y0) + fx * value(x1, y0);
    const float bottom = (1 - fx) * value(x0, y1) + fx * value(x1, y1);
    return (1 - fy) * top + fy * bottom;
  };
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      if (skeleton.at<uchar>(y, x) == 0) continue;
      edges.strength.at<float>(y, x) = lee.at<float>(y, x);
      const cv::Vec2f g = edges.gradient.at<cv::Vec2f>(y, x);
      const auto norm = static_cast<float>(
          std::sqrt(static_cast<double>(g[0]) * g[0] + static_cast<double>(g[1]) * g[1]));
      if (!(norm > 1e-6f)) continue;
      // First-order interpolation of the zero crossing along the gradient, ahead or behind.
      const float nx = g[0] / norm;
      const float ny = g[1] / norm;
      const float here = value(x, y);
      float t = 0.0f;
      if (here != 0.0f) {
        const float ahead = sample(x + nx, y + ny);
        const float behind = sample(x - nx, y - ny);
        if ((here > 0) != (ahead > 0) && ahead != here) {
          t = here / (here - ahead);
        } else if ((here > 0) != (behind > 0) && behind != here) {
          t = -here / (here - behind);
        }
      }
      t = std::clamp(t, -1.0f, 1.0f);
      edges.subpixel_offset.at<cv::Vec2f>(y, x) = cv::Vec2f(t * nx, t * ny);
    }
  }
  return edges;
}

// The row loops of DetectEdges run with SIMD over 4 (strength, Laplacian) and 16 (zero
// crossings, from column 1, with at least the last column left to the scalar tail) pixels at a
// time. At every width from 1 to 50 (no SIMD step, one and two steps with every remainder) and
// at heights with and without interior rows, the outputs equal the pixel-by-pixel reference.
// Random grey levels put zero crossings above the strength threshold on most columns, the last
// ones included (checked below, so that a tail that drops or garbles a column is seen).
TEST(DetectEdges, EqualsAPixelByPixelReferenceAtEveryWidth) {
  constexpr int kMaxWidth = 50;
  const std::array<EdgeOptions, 2> options = {
      EdgeOptions{},
      EdgeOptions{.sigma_px = 0.7, .structuring_element_px = 5, .min_strength = 0.0}};
  // Skeleton pixels of the reference in each of the last three columns, per width.
  std::vector<std::array<int, 3>> in_last_columns(kMaxWidth + 1, {0, 0, 0});
  std::mt19937 rng(7);
  for (int width = 1; width <= kMaxWidth; ++width) {
    for (const int height : {1, 2, 3, 4, 7}) {
      for (int variant = 0; variant < 4; ++variant) {
        cv::Mat image(height, width, CV_8U);
        // Uniform grey levels, or a vertical step at a random column under mild noise.
        const int step_at = std::uniform_int_distribution<int>(0, width)(rng);
        std::uniform_int_distribution<int> grey(variant % 2 == 0 ? 0 : -6,
                                                variant % 2 == 0 ? 255 : 6);
        for (int y = 0; y < height; ++y) {
          for (int x = 0; x < width; ++x) {
            const int base = variant % 2 == 0 ? 0 : (x < step_at ? 60 : 180);
            image.at<uchar>(y, x) = cv::saturate_cast<uchar>(base + grey(rng));
          }
        }
        const EdgeOptions& option = options[variant / 2];
        SCOPED_TRACE("width " + std::to_string(width) + ", height " + std::to_string(height) +
                     ", variant " + std::to_string(variant));
        const EdgeMap want = DetectThesisPixelByPixel(option, image);
        ExpectIdentical(DetectEdges(option, image), want);
        for (int from_right = 0; from_right < std::min(3, width); ++from_right) {
          in_last_columns[width][from_right] +=
              cv::countNonZero(want.skeleton.col(width - 1 - from_right));
        }
        if (HasFailure()) return;  // one case's differences are enough to read
      }
    }
  }
  for (int width = 2; width <= kMaxWidth; ++width) {
    for (int from_right = 0; from_right < std::min(3, width); ++from_right) {
      EXPECT_GT(in_last_columns[width][from_right], 0)
          << "width " << width << ", column " << width - 1 - from_right;
    }
  }
}

TEST(EstimateNoiseGrey, RecoversTheNoiseOfADrawnImageWithEdges) {
  for (const double noise : {2.0, 8.0, 20.0}) {
    DrawnImage drawn(128, 128, 90);
    drawn.FillPolygon({{20.3, 30.1}, {100.7, 24.6}, {108.2, 90.4}, {30.5, 101.9}}, 170);
    const cv::Mat image = drawn.Finish(0.7, noise, 11);
    // Rounding to whole grey levels adds s.d. 0.29; the median of 15 876 responses is within a
    // few per cent; the edges of the quadrangle (about 6 % of the responses) bias it up a little.
    EXPECT_NEAR(EstimateNoiseGrey(image), noise, 0.1 * noise + 0.3) << noise;
  }
  EXPECT_LT(EstimateNoiseGrey(cv::Mat(16, 16, CV_8U, cv::Scalar(77))), 1e-12);
  EXPECT_THROW(EstimateNoiseGrey(cv::Mat(2, 16, CV_8U, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(EstimateNoiseGrey(cv::Mat(16, 16, CV_16U, cv::Scalar(0))), std::invalid_argument);
}

TEST(DetectEdges, NoiseAdaptiveSigmaFollowsTheImageNoise) {
  EdgeOptions options;
  options.sigma_px = 1.5;
  options.min_sigma_px = 1.0;
  options.sigma_per_noise_grey = 0.1;
  const cv::Mat clean = StepImage({48.3, 47.6}, 0.3, 2.0, 3);
  const cv::Mat noisy = StepImage({48.3, 47.6}, 0.3, 12.0, 3);
  const EdgeMap from_clean = DetectEdges(options, clean);
  const EdgeMap from_noisy = DetectEdges(options, noisy);
  EXPECT_NEAR(from_clean.sigma_px, 1.0, 1e-12);  // 0.1 × about 2, clamped to min_sigma_px
  EXPECT_NEAR(from_noisy.sigma_px, 0.1 * from_noisy.noise_grey, 1e-12);
  EXPECT_GT(from_noisy.noise_grey, 10.0);
  EXPECT_LT(from_noisy.noise_grey, 14.0);
  options.sigma_per_noise_grey = 0.0;  // off: σ = sigma_px, the noise is not estimated
  const EdgeMap fixed = DetectEdges(options, clean);
  EXPECT_EQ(fixed.sigma_px, 1.5);
  EXPECT_EQ(fixed.noise_grey, 0.0);
  options.min_sigma_px = 2.0;  // above sigma_px: ignored while off, an error when on
  EXPECT_NO_THROW(options.Check());
  options.sigma_per_noise_grey = 0.1;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options.min_sigma_px = 1.0;
  options.sigma_per_noise_grey = -0.1;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::recog
