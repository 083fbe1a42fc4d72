#include "recog/edges.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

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
