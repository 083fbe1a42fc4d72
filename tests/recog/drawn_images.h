// Synthetic grey images with known geometry for the 2-D primitive tests: shapes are drawn at 8×
// resolution with sub-pixel vertices, averaged down (anti-aliasing), blurred and given Gaussian
// noise with a fixed seed. Coordinates are in output pixels, pixel centres at integers.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

namespace palletlab::recog::testing {

class DrawnImage {
 public:
  DrawnImage(int width, int height, double background)
      : canvas_(height * kFactor, width * kFactor, CV_8U, cv::Scalar(background)) {}

  // Paints the samples inside the polygon (even-odd rule). OpenCV's fillPoly rounds vertices to
  // whole canvas pixels, which moves edges by up to 1/8 px, so samples are tested exactly here.
  void FillPolygon(const std::vector<Eigen::Vector2d>& vertices_px, double grey) {
    Paint(vertices_px, grey, [&](const Eigen::Vector2d& p) {
      bool inside = false;
      for (size_t i = 0, j = vertices_px.size() - 1; i < vertices_px.size(); j = i++) {
        const Eigen::Vector2d& a = vertices_px[i];
        const Eigen::Vector2d& b = vertices_px[j];
        if ((a.y() > p.y()) != (b.y() > p.y()) &&
            p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
          inside = !inside;
        }
      }
      return inside;
    });
  }

  void FillEllipse(const Eigen::Vector2d& centre_px,
                   const Eigen::Vector2d& semi_axes_px,
                   double angle_rad,
                   double grey) {
    const Eigen::Vector2d u(std::cos(angle_rad), std::sin(angle_rad)), v(-u.y(), u.x());
    const double r = semi_axes_px.x();
    Paint({centre_px - Eigen::Vector2d(r, r), centre_px + Eigen::Vector2d(r, r)},
          grey,
          [&](const Eigen::Vector2d& p) {
            const Eigen::Vector2d d = p - centre_px;
            return std::pow(d.dot(u) / semi_axes_px.x(), 2) +
                       std::pow(d.dot(v) / semi_axes_px.y(), 2) <=
                   1.0;
          });
  }

  // Averages down, blurs with `blur_sigma_px` (0: none) and adds noise of `noise_grey` s.d.
  cv::Mat Finish(double blur_sigma_px, double noise_grey, unsigned seed) const {
    cv::Mat small;
    cv::resize(canvas_, small, canvas_.size() / kFactor, 0, 0, cv::INTER_AREA);
    cv::Mat grey;
    small.convertTo(grey, CV_32F);
    if (blur_sigma_px > 0) cv::GaussianBlur(grey, grey, cv::Size(0, 0), blur_sigma_px);
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, static_cast<float>(noise_grey));
    for (int y = 0; y < grey.rows; ++y) {
      for (int x = 0; x < grey.cols; ++x) grey.at<float>(y, x) += noise(rng);
    }
    cv::Mat image;
    grey.convertTo(image, CV_8U);
    return image;
  }

 private:
  static constexpr int kFactor = 8;
  // Sample (i, j) of the canvas sits at output coordinate ((i + 0.5) / 8 − 0.5, ...).
  template <typename Inside>
  void Paint(const std::vector<Eigen::Vector2d>& extent_px, double grey, Inside inside) {
    Eigen::Vector2d lo = extent_px.front(), hi = extent_px.front();
    for (const auto& p : extent_px) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const int i0 = std::max(0, static_cast<int>(std::floor((lo.x() + 0.5) * kFactor)));
    const int j0 = std::max(0, static_cast<int>(std::floor((lo.y() + 0.5) * kFactor)));
    const int i1 =
        std::min(canvas_.cols - 1, static_cast<int>(std::ceil((hi.x() + 0.5) * kFactor)));
    const int j1 =
        std::min(canvas_.rows - 1, static_cast<int>(std::ceil((hi.y() + 0.5) * kFactor)));
    const auto value = static_cast<uchar>(std::clamp(grey, 0.0, 255.0));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const Eigen::Vector2d p((i + 0.5) / kFactor - 0.5, (j + 0.5) / kFactor - 0.5);
        if (inside(p)) canvas_.at<uchar>(j, i) = value;
      }
    }
  }
  cv::Mat canvas_;
};

}  // namespace palletlab::recog::testing
