// The image position of a bright spot (the calibration LED of thesis §4.6: "the location of the
// led blob in the image is measured for both cameras"): threshold, connected components, and the
// sub-pixel intensity-weighted centroid of the brightest component.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <ostream>

namespace palletlab::recog {

struct BlobCentroidOptions {
  // A pixel belongs to a blob when it exceeds the background (the image median) by this, grey.
  double threshold_grey = 20.0;
  int min_area_px = 2;  // smaller components are noise
  // Pixels within this distance of the component (dilation, px) also weigh in, so the dim
  // anti-aliased rim below the threshold counts and the centroid is not biased towards the core.
  int rim_px = 2;
  void Check() const;  // throws std::invalid_argument naming the field
};

struct BlobCentroid {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // centroid, image frame of DESIGN §2
  int area_px = 0;                                  // pixels above the threshold
  double peak_grey = 0.0;                           // brightest pixel
  bool saturated = false;                           // some pixel at 255
};

// The centroid of the component with the largest total intensity above background, weights
// (grey − background) clipped at 0 over the component dilated by rim_px (cv::moments of the
// weight image). Nothing when no component passes. Throws std::invalid_argument for an image
// that is not 8-bit single-channel.
std::optional<BlobCentroid> FindBlobCentroid(const cv::Mat& grey,
                                             const BlobCentroidOptions& options = {});

std::ostream& operator<<(std::ostream& os, const BlobCentroid& blob);

}  // namespace palletlab::recog
