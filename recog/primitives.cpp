#include "recog/primitives.h"

#include <algorithm>
#include <chrono>
#include <iterator>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace palletlab::recog {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

cv::Point2d ToCv(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

}  // namespace

void PrimitiveOptions::Check() const {
  // Each step's message already names its options struct and field.
  edges.Check();
  chains.Check();
  lines.Check();
  line_graph.Check();
  ellipses.Check();
}

PrimitiveOptions RenderedImagePrimitiveOptions(EdgeMethod method) {
  PrimitiveOptions options;
  options.edges.method = method;
  options.edges.sigma_px = 1.5;
  options.lines.max_distance_px = 2.0;
  options.lines.trim_distance_px = 0.5;
  options.lines.merge_angle_rad = 0.15;
  options.lines.merge_offset_px = 1.5;
  // Ellipses: measured on all 56 frames of run56, the tighter RMS keeps the recall (28 %) and
  // raises the precision from 50 % to 69 % (noise pieces grouped by the search fit worse).
  options.ellipses.max_rms_px = 0.3;
  // Normal agreement (issue 6 ellipse10): 90 % of an ellipse's points with the gradient within
  // 20° of its normal. On the main dataset (56 pairs of thesis_protocol_quick) ellipse
  // precision 67.7 → 75.0 % at the same recall (34.2 %): the rejected ellipses were fitted
  // through pieces of different contours (a rim and a silhouette line) that cross the ellipse.
  options.ellipses.min_normal_agreement = 0.9;
  if (method == EdgeMethod::kThesis) {
    options.edges.structuring_element_px = 7;
    options.edges.min_strength = 4.5;  // below the hysteresis T1
    options.chains.t1 = 8.0;
    options.chains.t2 = 300.0;
    // Weak chains extend strong lines, or stand alone as long straight lines: every zero crossing
    // kept (min_strength) may join one, and a chain of a few pixels may (see the header).
    options.chains.weak_t1 = 4.5;
    options.chains.weak_t2 = 25.0;
    // Noise-adaptive smoothing (EdgeOptions::sigma_per_noise_grey): σ = clamp(0.3 × noise, 0.8,
    // 1.5), so σ 0.8 up to a noise of 2.7 grey levels and 1.5 from 5. The renders with adaptive
    // sampling (issue 5) measure 1.98 (EstimateNoiseGrey: the sensor's noise, on the pallet;
    // 2.2–2.7 on random_pallet) and get σ 0.8–0.82; renders as noisy as the 16-spp ones before
    // it (about 16) keep the 1.5 they were tuned with. See the header for the figures.
    options.edges.sigma_per_noise_grey = 0.3;
    options.edges.min_sigma_px = 0.8;
    // Long straight weak lines kept alone (see the header).
    options.lines.weak_min_length_px = 20.0;
  } else {
    options.edges.canny_low_threshold = 4.0;
    options.edges.canny_high_threshold = 8.0;
    options.chains.t1 = 0.0;  // Canny's hysteresis has already chosen the edges
    options.chains.t2 = 0.0;
  }
  return options;
}

ImagePrimitives DetectPrimitives(const PrimitiveOptions& options, const cv::Mat& grey) {
  options.Check();
  ImagePrimitives result;
  auto start = Clock::now();
  result.edges = DetectEdges(options.edges, grey);
  const EdgeMap& edges = result.edges;
  result.times.edges_s = SecondsSince(start);

  start = Clock::now();
  const std::vector<Chain> chains = ExtractChains(options.chains, edges);
  result.times.chains_s = SecondsSince(start);

  start = Clock::now();
  result.lines = BuildLineGraph(options.line_graph, FitLines(options.lines, chains, edges));
  result.times.lines_s = SecondsSince(start);

  start = Clock::now();
  // Hysteresis chains serve only to extend strong lines (ChainOptions::weak_t1).
  std::vector<Chain> strong_chains;
  std::copy_if(chains.begin(), chains.end(), std::back_inserter(strong_chains), [](const Chain& c) {
    return !c.weak;
  });
  result.ellipses = DetectEllipses(options.ellipses, strong_chains, edges);
  result.times.ellipses_s = SecondsSince(start);
  return result;
}

cv::Mat DrawPrimitives(const cv::Mat& grey, const ImagePrimitives& primitives) {
  cv::Mat overlay;
  cv::cvtColor(grey, overlay, cv::COLOR_GRAY2BGR);
  const cv::Scalar green(0, 220, 0);
  const cv::Scalar red(0, 0, 255);
  for (const LineSegment2d& line : primitives.lines.segments) {
    cv::line(overlay, ToCv(line.start_px), ToCv(line.end_px), green, 1, cv::LINE_AA);
    cv::circle(overlay, ToCv(line.start_px), 2, green, 1, cv::LINE_AA);
    cv::circle(overlay, ToCv(line.end_px), 2, green, 1, cv::LINE_AA);
  }
  for (const Ellipse2d& e : primitives.ellipses) {
    const cv::RotatedRect box(
        cv::Point2f(static_cast<float>(e.centre_px.x()), static_cast<float>(e.centre_px.y())),
        cv::Size2f(static_cast<float>(2 * e.semi_axes_px.x()),
                   static_cast<float>(2 * e.semi_axes_px.y())),
        static_cast<float>(e.angle_rad * 180.0 / std::numbers::pi));
    cv::ellipse(overlay, box, red, 1, cv::LINE_AA);
  }
  return overlay;
}

std::ostream& operator<<(std::ostream& os, const ImagePrimitives& primitives) {
  return os << "ImagePrimitives{" << primitives.lines.segments.size() << " lines, "
            << primitives.lines.junctions.size() << " junctions, " << primitives.ellipses.size()
            << " ellipses, " << primitives.times.TotalSeconds() << " s}";
}

}  // namespace palletlab::recog
