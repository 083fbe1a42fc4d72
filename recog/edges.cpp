#include "recog/edges.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "recog/skeleton.h"

namespace palletlab::recog {
namespace {

// Bilinear sample of a CV_32F image at (x, y), pixel centres at integers, clamped at the border.
float Sample(const cv::Mat& image, float x, float y) {
  x = std::clamp(x, 0.0f, static_cast<float>(image.cols - 1));
  y = std::clamp(y, 0.0f, static_cast<float>(image.rows - 1));
  const int x0 = std::min(static_cast<int>(x), image.cols - 2 < 0 ? 0 : image.cols - 2);
  const int y0 = std::min(static_cast<int>(y), image.rows - 2 < 0 ? 0 : image.rows - 2);
  const int x1 = std::min(x0 + 1, image.cols - 1);
  const int y1 = std::min(y0 + 1, image.rows - 1);
  const float fx = x - static_cast<float>(x0);
  const float fy = y - static_cast<float>(y0);
  const float top = (1 - fx) * image.at<float>(y0, x0) + fx * image.at<float>(y0, x1);
  const float bottom = (1 - fx) * image.at<float>(y1, x0) + fx * image.at<float>(y1, x1);
  return (1 - fy) * top + fy * bottom;
}

// Memory reused between calls on one thread. A fresh 512 × 512 image costs a page fault per
// 4 KiB page, and on the (virtualised) machines we measure on a fault costs 10-20 µs: with the
// heap handing back fresh pages, the ~1300 faults of one call took 20 ms, more than all the
// arithmetic. cv::Mat::create keeps the memory of a matrix of the same size and type.
struct EdgeScratch {
  cv::Mat smoothed, dilated, eroded, nll, badness;  // CV_32F
  // Outputs, handed out again only once the caller has released them (ReusedOutput).
  cv::Mat strength, skeleton, subpixel_offset, gradient;
};

EdgeScratch& ThreadScratch() {
  thread_local EdgeScratch scratch;
  return scratch;
}

// `cache` made `size` × `type`, in its old memory when nothing but `cache` holds that (the
// caller has dropped the EdgeMap it was returned in); otherwise in new memory, so that an
// EdgeMap the caller keeps is never overwritten. The contents are undefined. The count is read
// atomically: another thread may drop the last result it was handed (OpenCV changes the count
// with atomic adds), and the acquire load orders that thread's last use before our writes.
cv::Mat ReusedOutput(cv::Mat& cache, cv::Size size, int type) {
  if (cache.u != nullptr &&
      std::atomic_ref<int>(cache.u->refcount).load(std::memory_order_acquire) != 1) {
    cache.release();
  }
  cache.create(size, type);
  return cache;
}

// `gradient` is made CV_32FC2; `gx` and `gy` are scratch images.
void GradientOf(const cv::Mat& smoothed, cv::Mat& gx, cv::Mat& gy, cv::Mat& gradient) {
  // Sobel 3×3 scaled by 1/8 gives the derivative in grey levels per pixel.
  cv::Sobel(smoothed, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  const std::array<cv::Mat, 2> parts = {gx, gy};
  cv::merge(parts.data(), parts.size(), gradient);
}

bool Opposite(float a, float b) { return (a > 0 && b < 0) || (a < 0 && b > 0); }

// Whether (x, y) is marked as a zero crossing of `nll` (rows `above`, `here`, `below`, null off
// the image): of two 4-neighbours straddling a sign change, the one nearer to zero (the left or
// upper one on a tie); a pixel exactly at zero between opposite signs too.
bool CrossingAt(const float* above, const float* here, const float* below, int x, int cols) {
  const float a = here[x];
  if (x + 1 < cols && Opposite(a, here[x + 1]) && std::abs(a) <= std::abs(here[x + 1])) return true;
  if (x > 0 && Opposite(here[x - 1], a) && !(std::abs(here[x - 1]) <= std::abs(a))) return true;
  if (below != nullptr && Opposite(a, below[x]) && std::abs(a) <= std::abs(below[x])) return true;
  if (above != nullptr && Opposite(above[x], a) && !(std::abs(above[x]) <= std::abs(a)))
    return true;
  if (a == 0.0f) {
    const bool horizontal = x > 0 && x + 1 < cols && here[x - 1] * here[x + 1] < 0;
    const bool vertical = above != nullptr && below != nullptr && above[x] * below[x] < 0;
    return horizontal || vertical;
  }
  return false;
}

// Marks (255) the zero crossings of `nll` (CrossingAt) where `lee` > min_strength into row y of
// `marks` (CV_8U, the size of nll), 0 elsewhere; reads rows y − 1 to y + 1 of nll. Hand-written:
// OpenCV has no zero-crossing operator. Each pixel decides from its own neighbours whether a
// crossing marks it, so a row is written once, the strength mask applied in the same pass, and the
// interior done 16 pixels at a time with OpenCV's universal intrinsics (the same comparisons and
// products as CrossingAt, so the same marks); noise puts crossings on about every other pixel of a
// flat area, where the branches of a pixel-by-pixel loop were mispredicted.
void ZeroCrossingRow(
    const cv::Mat& nll, const cv::Mat& lee, float min_strength, int y, cv::Mat& marks) {
  const int cols = nll.cols;
  const int rows = nll.rows;
  const float* here = nll.ptr<float>(y);
  const float* below = y + 1 < rows ? nll.ptr<float>(y + 1) : nullptr;
  const float* above = y > 0 ? nll.ptr<float>(y - 1) : nullptr;
  const float* strength = lee.ptr<float>(y);
  uchar* mark = marks.ptr<uchar>(y);
  const auto scalar = [&](int x) {
    mark[x] = strength[x] > min_strength && CrossingAt(above, here, below, x, cols) ? 255 : 0;
  };
  int x = 0;
  if (above != nullptr && below != nullptr) {
#if CV_SIMD128
    scalar(x++);
    constexpr int kStep = 16;
    const cv::v_float32x4 zero = cv::v_setzero_f32();
    const cv::v_float32x4 threshold = cv::v_setall_f32(min_strength);
    const auto four = [&](int at) {
      const cv::v_float32x4 a = cv::v_load(here + at);
      const cv::v_float32x4 l = cv::v_load(here + at - 1);
      const cv::v_float32x4 r = cv::v_load(here + at + 1);
      const cv::v_float32x4 u = cv::v_load(above + at);
      const cv::v_float32x4 d = cv::v_load(below + at);
      const cv::v_float32x4 ap = a > zero, an = a < zero;
      const cv::v_float32x4 abs_a = cv::v_abs(a);
      const cv::v_float32x4 h1 = ((ap & (r < zero)) | (an & (r > zero))) & (abs_a <= cv::v_abs(r));
      const cv::v_float32x4 h2 = (((l > zero) & an) | ((l < zero) & ap)) & ~(cv::v_abs(l) <= abs_a);
      const cv::v_float32x4 v1 = ((ap & (d < zero)) | (an & (d > zero))) & (abs_a <= cv::v_abs(d));
      const cv::v_float32x4 v2 = (((u > zero) & an) | ((u < zero) & ap)) & ~(cv::v_abs(u) <= abs_a);
      const cv::v_float32x4 z = (a == zero) & (((l * r) < zero) | ((u * d) < zero));
      const cv::v_float32x4 on = (h1 | h2 | v1 | v2 | z) & (cv::v_load(strength + at) > threshold);
      return cv::v_reinterpret_as_s32(on);  // all ones (−1) or 0 per pixel
    };
    for (; x + kStep < cols; x += kStep) {
      const cv::v_int16x8 low = cv::v_pack(four(x), four(x + 4));
      const cv::v_int16x8 high = cv::v_pack(four(x + 8), four(x + 12));
      cv::v_store(mark + x, cv::v_reinterpret_as_u8(cv::v_pack(low, high)));
    }
#endif
  }
  for (; x < cols; ++x) scalar(x);
}

// The sub-pixel offset (first-order interpolation of the zero crossing of `nll` along the
// gradient) of skeleton pixel (x, y), as in the original loop; `norm` > 1e-6.
cv::Vec2f SubpixelOffset(const cv::Mat& nll, int x, int y, const cv::Vec2f& g, float norm) {
  const float nx = g[0] / norm;
  const float ny = g[1] / norm;
  const float here = nll.at<float>(y, x);
  float t = 0.0f;
  if (here != 0.0f) {
    const float ahead = Sample(nll, x + nx, y + ny);
    if ((here > 0) != (ahead > 0) && ahead != here) {
      t = here / (here - ahead);
    } else {
      const float behind = Sample(nll, x - nx, y - ny);
      if ((here > 0) != (behind > 0) && behind != here) t = -here / (here - behind);
    }
  }
  t = std::clamp(t, -1.0f, 1.0f);
  return cv::Vec2f(t * nx, t * ny);
}

// std::hypot for floats as glibc (2.35) computes it, the square root of the sum of squares in
// double rounded once, inline: the libm call was a tenth of the sub-pixel loop. Equal to
// std::hypot on 2 × 10^8 random pairs (uniform in ±300 and random bit patterns up to 1e18).
// Infinite or NaN gradients cannot occur (an 8-bit image's are below 256 grey levels per pixel).
float Hypot(float a, float b) {
  const double da = a;
  const double db = b;
  return static_cast<float>(std::sqrt(da * da + db * db));
}

// `smoothed` is read only; the working images live in `scratch`.
EdgeMap DetectThesis(const EdgeOptions& options, const cv::Mat& smoothed, EdgeScratch& scratch) {
  const cv::Mat element = cv::getStructuringElement(
      cv::MORPH_RECT, cv::Size(options.structuring_element_px, options.structuring_element_px));
  cv::Mat& dilated = scratch.dilated;
  cv::Mat& eroded = scratch.eroded;
  cv::dilate(smoothed, dilated, element, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::erode(smoothed, eroded, element, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  EdgeMap edges;
  edges.strength = ReusedOutput(scratch.strength, smoothed.size(), CV_32F);
  edges.skeleton = ReusedOutput(scratch.skeleton, smoothed.size(), CV_8U);
  edges.subpixel_offset = ReusedOutput(scratch.subpixel_offset, smoothed.size(), CV_32FC2);
  edges.gradient = ReusedOutput(scratch.gradient, smoothed.size(), CV_32FC2);
  // One pass over the three images (instead of five OpenCV expressions with their temporaries):
  // Lee, Haralick & Shapiro's strength, the smaller of the dilation and erosion residues, and
  // van Vliet, Young & Beckers' nonlinear Laplacian, zero at the edge of a symmetric step, with
  // its magnitude, the badness of the thinning. Each value is rounded as the expressions
  // rounded it: (d − s), (s − e); (d + e) − 2 s.
  cv::Mat& lee = edges.strength;  // zeroed off the skeleton below
  cv::Mat& nll = scratch.nll;
  cv::Mat& badness = scratch.badness;
  nll.create(smoothed.size(), CV_32F);
  badness.create(smoothed.size(), CV_32F);
  // Row-pipelined with the zero crossings, which need the next row of nll: the rows they read
  // are still in the cache.
  const auto min_strength = static_cast<float>(options.min_strength);
  for (int y = 0; y < smoothed.rows; ++y) {
    const float* s = smoothed.ptr<float>(y);
    const float* d = dilated.ptr<float>(y);
    const float* e = eroded.ptr<float>(y);
    float* strength = lee.ptr<float>(y);
    float* laplacian = nll.ptr<float>(y);
    float* bad = badness.ptr<float>(y);
    int x = 0;
#if CV_SIMD128
    // Four pixels at a time (the compiler left the loop scalar). v_min returns its second
    // argument on a tie where std::min returns the first, the same value: neither residue is
    // ever −0 (d ≥ s ≥ e, and v − v is +0).
    const cv::v_float32x4 two = cv::v_setall_f32(2.0f);
    for (; x + 4 <= smoothed.cols; x += 4) {
      const cv::v_float32x4 sv = cv::v_load(s + x);
      const cv::v_float32x4 dv = cv::v_load(d + x);
      const cv::v_float32x4 ev = cv::v_load(e + x);
      cv::v_store(strength + x, cv::v_min(dv - sv, sv - ev));
      const cv::v_float32x4 lap = (dv + ev) - two * sv;
      cv::v_store(laplacian + x, lap);
      cv::v_store(bad + x, cv::v_abs(lap));
    }
#endif
    for (; x < smoothed.cols; ++x) {
      strength[x] = std::min(d[x] - s[x], s[x] - e[x]);
      const float sum = d[x] + e[x];
      laplacian[x] = sum - 2.0f * s[x];
      bad[x] = std::abs(laplacian[x]);
    }
    if (y > 0) ZeroCrossingRow(nll, lee, min_strength, y - 1, edges.skeleton);
  }
  ZeroCrossingRow(nll, lee, min_strength, smoothed.rows - 1, edges.skeleton);

  GradientOf(smoothed, dilated, eroded, edges.gradient);  // their memory reused
  ThinToSkeleton(badness, edges.skeleton);

  edges.subpixel_offset.setTo(cv::Scalar::all(0));
  for (int y = 0; y < nll.rows; ++y) {
    const uchar* on = edges.skeleton.ptr<uchar>(y);
    const cv::Vec2f* gradient = edges.gradient.ptr<cv::Vec2f>(y);
    float* strength = edges.strength.ptr<float>(y);
    cv::Vec2f* offset_out = edges.subpixel_offset.ptr<cv::Vec2f>(y);
    for (int x = 0; x < nll.cols; ++x) strength[x] = on[x] != 0 ? strength[x] : 0.0f;
    ForEachSetPixel(on, nll.cols, [&](int x) {
      // First-order (linear) interpolation of the zero crossing along the gradient direction.
      const cv::Vec2f g = gradient[x];
      const float norm = Hypot(g[0], g[1]);
      if (norm > 1e-6f) offset_out[x] = SubpixelOffset(nll, x, y, g, norm);
    });
  }
  return edges;
}

EdgeMap DetectCanny(const EdgeOptions& options, const cv::Mat& smoothed) {
  EdgeMap edges;
  cv::Mat gx, gy;
  GradientOf(smoothed, gx, gy, edges.gradient);
  // cv::Canny on 16-bit derivatives; a fixed-point scale of 16 keeps sub-grey-level precision.
  constexpr double kFixedPoint = 16.0;
  std::vector<cv::Mat> g;
  cv::split(edges.gradient, g);
  cv::Mat dx, dy;
  g[0].convertTo(dx, CV_16S, kFixedPoint);
  g[1].convertTo(dy, CV_16S, kFixedPoint);
  cv::Canny(dx,
            dy,
            edges.skeleton,
            options.canny_low_threshold * kFixedPoint,
            options.canny_high_threshold * kFixedPoint,
            true);
  cv::Mat magnitude;
  cv::magnitude(g[0], g[1], magnitude);
  cv::Mat badness = -magnitude;  // remove the weakest pixels first when thinning
  ThinToSkeleton(badness, edges.skeleton);

  edges.strength = cv::Mat::zeros(smoothed.size(), CV_32F);
  edges.subpixel_offset = cv::Mat::zeros(smoothed.size(), CV_32FC2);
  for (int y = 0; y < smoothed.rows; ++y) {
    for (int x = 0; x < smoothed.cols; ++x) {
      if (edges.skeleton.at<uchar>(y, x) == 0) continue;
      const float here = magnitude.at<float>(y, x);
      edges.strength.at<float>(y, x) = here;
      const cv::Vec2f gxy = edges.gradient.at<cv::Vec2f>(y, x);
      if (!(here > 1e-6f)) continue;
      const float nx = gxy[0] / here;
      const float ny = gxy[1] / here;
      // Parabola through the magnitude at −n, 0, +n: its vertex is the sub-pixel maximum.
      const float ahead = Sample(magnitude, x + nx, y + ny);
      const float behind = Sample(magnitude, x - nx, y - ny);
      const float curvature = behind - 2.0f * here + ahead;
      float t = curvature < 0.0f ? 0.5f * (behind - ahead) / curvature : 0.0f;
      t = std::clamp(t, -1.0f, 1.0f);
      edges.subpixel_offset.at<cv::Vec2f>(y, x) = cv::Vec2f(t * nx, t * ny);
    }
  }
  return edges;
}

}  // namespace

void EdgeOptions::Check() const {
  if (!(sigma_px > 0.0 && sigma_px <= 20.0)) {
    throw std::invalid_argument("EdgeOptions.sigma_px must be in (0, 20], got " +
                                std::to_string(sigma_px));
  }
  if (!(std::isfinite(sigma_per_noise_grey) && sigma_per_noise_grey >= 0.0)) {
    throw std::invalid_argument("EdgeOptions.sigma_per_noise_grey must be finite and >= 0, got " +
                                std::to_string(sigma_per_noise_grey));
  }
  if (sigma_per_noise_grey > 0.0 && !(min_sigma_px > 0.0 && min_sigma_px <= sigma_px)) {
    throw std::invalid_argument("EdgeOptions.min_sigma_px must be in (0, sigma_px], got " +
                                std::to_string(min_sigma_px));
  }
  if (!(min_strength >= 0.0)) throw std::invalid_argument("EdgeOptions.min_strength < 0");
  if (structuring_element_px < 3 || structuring_element_px % 2 == 0) {
    throw std::invalid_argument("EdgeOptions.structuring_element_px must be odd and >= 3");
  }
  if (!(canny_low_threshold > 0.0 && canny_high_threshold >= canny_low_threshold)) {
    throw std::invalid_argument(
        "EdgeOptions.canny_low_threshold/canny_high_threshold must satisfy 0 < low <= high");
  }
}

EdgeMap DetectEdges(const EdgeOptions& options, const cv::Mat& image) {
  options.Check();
  if (image.empty() || image.type() != CV_8UC1) {
    throw std::invalid_argument("DetectEdges: image must be a non-empty CV_8UC1 cv::Mat");
  }
  double noise_grey = 0.0;
  double sigma_px = options.sigma_px;
  if (options.sigma_per_noise_grey > 0.0 && image.rows >= 3 && image.cols >= 3) {
    noise_grey = EstimateNoiseGrey(image);
    sigma_px =
        std::clamp(options.sigma_per_noise_grey * noise_grey, options.min_sigma_px, sigma_px);
  }
  EdgeScratch& scratch = ThreadScratch();
  cv::Mat& smoothed = scratch.smoothed;
  image.convertTo(smoothed, CV_32F);
  cv::GaussianBlur(smoothed, smoothed, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_REPLICATE);
  EdgeMap edges;
  switch (options.method) {
    case EdgeMethod::kThesis:
      edges = DetectThesis(options, smoothed, scratch);
      break;
    case EdgeMethod::kCanny:
      edges = DetectCanny(options, smoothed);
      break;
    default:
      throw std::invalid_argument("EdgeOptions.method has an unknown value");
  }
  edges.sigma_px = sigma_px;
  edges.noise_grey = noise_grey;
  return edges;
}

double EstimateNoiseGrey(const cv::Mat& image) {
  if (image.type() != CV_8UC1 || image.rows < 3 || image.cols < 3) {
    throw std::invalid_argument("EstimateNoiseGrey: image must be CV_8UC1 of at least 3 x 3");
  }
  // Hand-written rather than cv::filter2D + a median: the response of the integer kernel
  // [1 −2 1; −2 4 −2; 1 −2 1] is an integer in [−2040, 2040], so a histogram of its absolute
  // value gives the median in one pass without sorting.
  constexpr int kMaxResponse = 8 * 255 + 1;
  std::array<int, kMaxResponse> histogram{};
  for (int y = 1; y + 1 < image.rows; ++y) {
    const uchar* above = image.ptr<uchar>(y - 1);
    const uchar* here = image.ptr<uchar>(y);
    const uchar* below = image.ptr<uchar>(y + 1);
    for (int x = 1; x + 1 < image.cols; ++x) {
      const int corners = above[x - 1] + above[x + 1] + below[x - 1] + below[x + 1];
      const int sides = above[x] + below[x] + here[x - 1] + here[x + 1];
      const int response = corners - 2 * sides + 4 * here[x];
      ++histogram[static_cast<size_t>(std::abs(response))];
    }
  }
  const long long count = static_cast<long long>(image.rows - 2) * (image.cols - 2);
  long long seen = 0;
  int median = 0;
  while (median + 1 < kMaxResponse && 2 * (seen + histogram[median]) < count) {
    seen += histogram[median];
    ++median;
  }
  return static_cast<double>(median) / (0.6745 * 6.0);
}

std::ostream& operator<<(std::ostream& os, EdgeMethod method) {
  switch (method) {
    case EdgeMethod::kThesis:
      return os << "thesis";
    case EdgeMethod::kCanny:
      return os << "canny";
  }
  return os << "unknown";
}

}  // namespace palletlab::recog
