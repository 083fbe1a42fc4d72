#include "recog/blob_centroid.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace palletlab::recog {

void BlobCentroidOptions::Check() const {
  if (!(threshold_grey > 0 && threshold_grey < 255))
    throw std::invalid_argument("BlobCentroidOptions.threshold_grey must be in (0, 255)");
  if (min_area_px < 1) throw std::invalid_argument("BlobCentroidOptions.min_area_px must be >= 1");
  if (rim_px < 0) throw std::invalid_argument("BlobCentroidOptions.rim_px must be >= 0");
}

std::optional<BlobCentroid> FindBlobCentroid(const cv::Mat& grey,
                                             const BlobCentroidOptions& options) {
  options.Check();
  if (grey.empty() || grey.type() != CV_8UC1)
    throw std::invalid_argument("FindBlobCentroid: need a non-empty 8-bit single-channel image");
  // Background: the median grey value (the LED covers a small part of the image).
  std::vector<std::uint8_t> values(grey.begin<std::uint8_t>(), grey.end<std::uint8_t>());
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  const double background = values[values.size() / 2];
  cv::Mat weight;
  grey.convertTo(weight, CV_64F, 1.0, -background);
  weight = cv::max(weight, 0.0);
  cv::Mat mask = weight > options.threshold_grey;
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<double> sums(count, 0.0);  // total weight per component
  for (int v = 0; v < labels.rows; ++v) {
    for (int u = 0; u < labels.cols; ++u) sums[labels.at<int>(v, u)] += weight.at<double>(v, u);
  }
  int best = -1;
  double best_sum = 0.0;
  for (int label = 1; label < count; ++label) {
    if (stats.at<int>(label, cv::CC_STAT_AREA) < options.min_area_px) continue;
    const double sum = sums[label];
    if (sum > best_sum) {
      best_sum = sum;
      best = label;
    }
  }
  if (best < 0) return std::nullopt;
  cv::Mat region = labels == best;
  if (options.rim_px > 0) {
    cv::dilate(region,
               region,
               cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                         cv::Size(2 * options.rim_px + 1, 2 * options.rim_px + 1)));
  }
  cv::Mat weighted = cv::Mat::zeros(weight.size(), CV_64F);
  weight.copyTo(weighted, region);
  const cv::Moments m = cv::moments(weighted, false);
  if (!(m.m00 > 0)) return std::nullopt;
  BlobCentroid blob;
  blob.pixel = Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);  // pixel centres at integers
  blob.area_px = stats.at<int>(best, cv::CC_STAT_AREA);
  double peak = 0.0;
  cv::minMaxLoc(grey, nullptr, &peak, nullptr, nullptr, labels == best);
  blob.peak_grey = peak;
  blob.saturated = peak >= 255.0;
  return blob;
}

std::ostream& operator<<(std::ostream& os, const BlobCentroid& blob) {
  return os << "BlobCentroid{(" << blob.pixel.x() << ", " << blob.pixel.y() << ") px, area "
            << blob.area_px << " px, peak " << blob.peak_grey
            << (blob.saturated ? ", saturated}" : "}");
}

}  // namespace palletlab::recog
