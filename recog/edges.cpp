#include "recog/edges.h"

#include <algorithm>
#include <array>
#include <cmath>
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

// `gx` and `gy` are scratch images (reused when already CV_32F of the right size).
cv::Mat GradientOf(const cv::Mat& smoothed, cv::Mat& gx, cv::Mat& gy) {
  cv::Mat gradient;
  // Sobel 3×3 scaled by 1/8 gives the derivative in grey levels per pixel.
  cv::Sobel(smoothed, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::merge(std::vector<cv::Mat>{gx, gy}, gradient);
  return gradient;
}

// Marks the zero crossings of `nll` between 4-neighbours where `lee` > min_strength: of the two
// pixels straddling a sign change, the one nearer to zero; a pixel exactly at zero between
// opposite signs is marked too. Hand-written: OpenCV has no zero-crossing operator.
cv::Mat ZeroCrossings(const cv::Mat& nll, const cv::Mat& lee, float min_strength) {
  cv::Mat marks = cv::Mat::zeros(nll.size(), CV_8U);
  const int cols = nll.cols;
  const auto opposite = [](float a, float b) { return (a > 0 && b < 0) || (a < 0 && b > 0); };
  for (int y = 0; y < nll.rows; ++y) {
    const float* here = nll.ptr<float>(y);
    const float* below = y + 1 < nll.rows ? nll.ptr<float>(y + 1) : nullptr;
    const float* above = y > 0 ? nll.ptr<float>(y - 1) : nullptr;
    uchar* mark = marks.ptr<uchar>(y);
    uchar* mark_below = below != nullptr ? marks.ptr<uchar>(y + 1) : nullptr;
    for (int x = 0; x < cols; ++x) {
      const float a = here[x];
      if (x + 1 < cols && opposite(a, here[x + 1])) {
        (std::abs(a) <= std::abs(here[x + 1]) ? mark[x] : mark[x + 1]) = 255;
      }
      if (below != nullptr && opposite(a, below[x])) {
        (std::abs(a) <= std::abs(below[x]) ? mark[x] : mark_below[x]) = 255;
      }
      if (a == 0.0f) {
        const bool horizontal = x > 0 && x + 1 < cols && here[x - 1] * here[x + 1] < 0;
        const bool vertical = above != nullptr && below != nullptr && above[x] * below[x] < 0;
        if (horizontal || vertical) mark[x] = 255;
      }
    }
  }
  // Weak crossings go (a mask on the marks, as cv::Mat::setTo would apply).
  for (int y = 0; y < nll.rows; ++y) {
    const float* strength = lee.ptr<float>(y);
    uchar* mark = marks.ptr<uchar>(y);
    for (int x = 0; x < cols; ++x) {
      if (strength[x] <= min_strength) mark[x] = 0;
    }
  }
  return marks;
}

// `smoothed` is overwritten (its memory reused: fresh 512 × 512 images cost page faults).
EdgeMap DetectThesis(const EdgeOptions& options, cv::Mat& smoothed) {
  const cv::Mat element = cv::getStructuringElement(
      cv::MORPH_RECT, cv::Size(options.structuring_element_px, options.structuring_element_px));
  cv::Mat dilated, eroded;
  cv::dilate(smoothed, dilated, element, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::erode(smoothed, eroded, element, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  // One pass over the three images (instead of five OpenCV expressions with their temporaries):
  // Lee, Haralick & Shapiro's strength, the smaller of the dilation and erosion residues, and
  // van Vliet, Young & Beckers' nonlinear Laplacian, zero at the edge of a symmetric step.
  // Each value is rounded as the expressions rounded it: (d − s), (s − e); (d + e) − 2 s.
  cv::Mat lee(smoothed.size(), CV_32F);
  cv::Mat nll(smoothed.size(), CV_32F);
  for (int y = 0; y < smoothed.rows; ++y) {
    const float* s = smoothed.ptr<float>(y);
    const float* d = dilated.ptr<float>(y);
    const float* e = eroded.ptr<float>(y);
    float* strength = lee.ptr<float>(y);
    float* laplacian = nll.ptr<float>(y);
    for (int x = 0; x < smoothed.cols; ++x) {
      strength[x] = std::min(d[x] - s[x], s[x] - e[x]);
      const float sum = d[x] + e[x];
      laplacian[x] = sum - 2.0f * s[x];
    }
  }

  EdgeMap edges;
  edges.gradient = GradientOf(smoothed, dilated, eroded);
  edges.skeleton = ZeroCrossings(nll, lee, static_cast<float>(options.min_strength));
  cv::Mat& badness = smoothed;  // |nll|, in the smoothed image's memory
  for (int y = 0; y < nll.rows; ++y) {
    const float* laplacian = nll.ptr<float>(y);
    float* bad = badness.ptr<float>(y);
    for (int x = 0; x < nll.cols; ++x) bad[x] = std::abs(laplacian[x]);
  }
  ThinToSkeleton(badness, edges.skeleton);

  edges.strength = lee;  // zeroed off the skeleton below
  edges.subpixel_offset = cv::Mat::zeros(nll.size(), CV_32FC2);
  for (int y = 0; y < nll.rows; ++y) {
    const uchar* on = edges.skeleton.ptr<uchar>(y);
    const float* laplacian = nll.ptr<float>(y);
    const cv::Vec2f* gradient = edges.gradient.ptr<cv::Vec2f>(y);
    float* strength = edges.strength.ptr<float>(y);
    cv::Vec2f* offset_out = edges.subpixel_offset.ptr<cv::Vec2f>(y);
    for (int x = 0; x < nll.cols; ++x) {
      if (on[x] == 0) {
        strength[x] = 0.0f;
        continue;
      }
      // First-order (linear) interpolation of the zero crossing along the gradient direction.
      const cv::Vec2f g = gradient[x];
      const float norm = std::hypot(g[0], g[1]);
      if (!(norm > 1e-6f)) continue;
      const float nx = g[0] / norm;
      const float ny = g[1] / norm;
      const float here = laplacian[x];
      const float ahead = Sample(nll, x + nx, y + ny);
      const float behind = Sample(nll, x - nx, y - ny);
      float t = 0.0f;
      if (here != 0.0f) {
        if ((here > 0) != (ahead > 0) && ahead != here) {
          t = here / (here - ahead);
        } else if ((here > 0) != (behind > 0) && behind != here) {
          t = -here / (here - behind);
        }
      }
      t = std::clamp(t, -1.0f, 1.0f);
      offset_out[x] = cv::Vec2f(t * nx, t * ny);
    }
  }
  return edges;
}

EdgeMap DetectCanny(const EdgeOptions& options, const cv::Mat& smoothed) {
  EdgeMap edges;
  cv::Mat gx, gy;
  edges.gradient = GradientOf(smoothed, gx, gy);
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
  cv::Mat smoothed;
  image.convertTo(smoothed, CV_32F);
  cv::GaussianBlur(smoothed, smoothed, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_REPLICATE);
  EdgeMap edges;
  switch (options.method) {
    case EdgeMethod::kThesis:
      edges = DetectThesis(options, smoothed);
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
