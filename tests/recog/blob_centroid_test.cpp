#include "recog/blob_centroid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <stdexcept>

namespace palletlab::recog {
namespace {

// A Gaussian spot of σ = 1.5 px and peak 200 on a background of 3, centred at (x, y).
cv::Mat Spot(double x, double y, int size = 32) {
  cv::Mat image(size, size, CV_8UC1);
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) {
      const double r2 = (u - x) * (u - x) + (v - y) * (v - y);
      image.at<std::uint8_t>(v, u) =
          cv::saturate_cast<std::uint8_t>(3.0 + 200.0 * std::exp(-r2 / (2 * 1.5 * 1.5)));
    }
  return image;
}

TEST(FindBlobCentroid, SubPixelCentreOfASpot) {
  for (const auto& [x, y] : {std::pair{15.0, 16.0}, {12.3, 17.8}, {20.55, 9.45}}) {
    const auto blob = FindBlobCentroid(Spot(x, y));
    ASSERT_TRUE(blob);
    // Quantisation to 8 bits and the cut-off at the rim bias the centroid by < 0.02 px.
    EXPECT_NEAR(blob->pixel.x(), x, 0.02) << *blob;
    EXPECT_NEAR(blob->pixel.y(), y, 0.02) << *blob;
    EXPECT_FALSE(blob->saturated);
    EXPECT_NEAR(blob->peak_grey, 203.0, 25.0);
  }
}

TEST(FindBlobCentroid, PicksTheBrightestBlobAndNothingOnADarkImage) {
  cv::Mat image = Spot(10, 10);
  cv::Mat dim = Spot(24, 24);
  image = cv::max(image, dim * 0.3);
  const auto blob = FindBlobCentroid(image);
  ASSERT_TRUE(blob);
  EXPECT_NEAR(blob->pixel.x(), 10.0, 0.05);
  EXPECT_FALSE(FindBlobCentroid(cv::Mat(16, 16, CV_8UC1, cv::Scalar(5))));
  EXPECT_THROW(FindBlobCentroid(cv::Mat(16, 16, CV_32F)), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::recog
