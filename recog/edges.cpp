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

cv::Mat GradientOf(const cv::Mat& smoothed) {
  cv::Mat gx, gy, gradient;
  // Sobel 3×3 scaled by 1/8 gives the derivative in grey levels per pixel.
  cv::Sobel(smoothed, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::merge(std::vector<cv::Mat>{gx, gy}, gradient);
  return gradient;
}

// Marks the zero crossings of `nll` between 4-neighbours: of the two pixels straddling a sign
// change, the one nearer to zero; a pixel exactly at zero between opposite signs is marked too.
cv::Mat ZeroCrossings(const cv::Mat& nll) {
  cv::Mat marks = cv::Mat::zeros(nll.size(), CV_8U);
  const auto mark_pair = [&](int x0, int y0, int x1, int y1) {
    const float a = nll.at<float>(y0, x0);
    const float b = nll.at<float>(y1, x1);
    if ((a > 0 && b < 0) || (a < 0 && b > 0)) {
      if (std::abs(a) <= std::abs(b)) {
        marks.at<uchar>(y0, x0) = 255;
      } else {
        marks.at<uchar>(y1, x1) = 255;
      }
    }
  };
  for (int y = 0; y < nll.rows; ++y) {
    for (int x = 0; x < nll.cols; ++x) {
      if (x + 1 < nll.cols) mark_pair(x, y, x + 1, y);
      if (y + 1 < nll.rows) mark_pair(x, y, x, y + 1);
      if (nll.at<float>(y, x) == 0.0f) {
        const bool horizontal =
            x > 0 && x + 1 < nll.cols && nll.at<float>(y, x - 1) * nll.at<float>(y, x + 1) < 0;
        const bool vertical =
            y > 0 && y + 1 < nll.rows && nll.at<float>(y - 1, x) * nll.at<float>(y + 1, x) < 0;
        if (horizontal || vertical) marks.at<uchar>(y, x) = 255;
      }
    }
  }
  return marks;
}

EdgeMap DetectThesis(const EdgeOptions& options, const cv::Mat& smoothed) {
  const cv::Mat element = cv::getStructuringElement(
      cv::MORPH_RECT, cv::Size(options.structuring_element_px, options.structuring_element_px));
  cv::Mat dilated, eroded;
  cv::dilate(smoothed, dilated, element, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::erode(smoothed, eroded, element, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  // Lee, Haralick & Shapiro: the smaller of the dilation and erosion residues.
  const cv::Mat dilation_residue = dilated - smoothed;
  const cv::Mat erosion_residue = smoothed - eroded;
  cv::Mat lee;
  cv::min(dilation_residue, erosion_residue, lee);
  // van Vliet, Young & Beckers: nonlinear Laplacian, zero at the edge of a symmetric step.
  const cv::Mat nll = dilated + eroded - 2.0 * smoothed;

  EdgeMap edges;
  edges.gradient = GradientOf(smoothed);
  edges.skeleton = ZeroCrossings(nll);
  edges.skeleton.setTo(0, lee <= options.min_strength);
  cv::Mat badness = cv::abs(nll);
  ThinToSkeleton(badness, edges.skeleton);

  edges.strength = cv::Mat::zeros(smoothed.size(), CV_32F);
  edges.subpixel_offset = cv::Mat::zeros(smoothed.size(), CV_32FC2);
  for (int y = 0; y < smoothed.rows; ++y) {
    const uchar* on = edges.skeleton.ptr<uchar>(y);
    for (int x = 0; x < smoothed.cols; ++x) {
      if (on[x] == 0) continue;
      edges.strength.at<float>(y, x) = lee.at<float>(y, x);
      // First-order (linear) interpolation of the zero crossing along the gradient direction.
      const cv::Vec2f g = edges.gradient.at<cv::Vec2f>(y, x);
      const float norm = std::hypot(g[0], g[1]);
      if (!(norm > 1e-6f)) continue;
      const float nx = g[0] / norm;
      const float ny = g[1] / norm;
      const float here = nll.at<float>(y, x);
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
      edges.subpixel_offset.at<cv::Vec2f>(y, x) = cv::Vec2f(t * nx, t * ny);
    }
  }
  return edges;
}

EdgeMap DetectCanny(const EdgeOptions& options, const cv::Mat& smoothed) {
  EdgeMap edges;
  edges.gradient = GradientOf(smoothed);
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
  cv::Mat smoothed;
  image.convertTo(smoothed, CV_32F);
  cv::GaussianBlur(
      smoothed, smoothed, cv::Size(0, 0), options.sigma_px, options.sigma_px, cv::BORDER_REPLICATE);
  switch (options.method) {
    case EdgeMethod::kThesis:
      return DetectThesis(options, smoothed);
    case EdgeMethod::kCanny:
      return DetectCanny(options, smoothed);
  }
  throw std::invalid_argument("EdgeOptions.method has an unknown value");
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
