// Issue 5 validation: the projected ground-truth edges (sim/feature_visibility.h) lie where
// OpenCV's Canny finds edges in the rendered image, and the Canny edges on the part lie on
// ground-truth edges. A prismatic catalogue part on the grey pallet under the default tubes,
// rendered at 16 spp by the full renderer and sensor (noise included), seen by the left camera of a
// 256 × 256 version of the default rig (about the default's 0.57 mm per pixel).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "scenes/default_rig.h"
#include "scenes/scene.h"
#include "scenes/scene_geometry.h"
#include "sim/feature_visibility.h"
#include "sim/ground_truth.h"
#include "sim/renderer.h"

namespace palletlab::sim {
namespace {

// Sample points along the ground-truth segments this far from a segment's ends are ignored (px):
// at a corner or where an occluder cuts an edge the image edge bends away, the smoothing before
// Canny rounds corners over about 3 σ (4.5 px), and Canny breaks edges at junctions.
constexpr double kEndMarginPx = 5.0;
// Spacing of the sample points along a segment, px.
constexpr double kSampleStepPx = 0.5;
// The image is smoothed by a Gaussian of this σ before Canny, against the path tracer's noise at
// 16 spp (about 15 % per pixel on the pallet) and the sensor's.
constexpr double kSmoothingSigmaPx = 1.5;
// A ground-truth edge is only expected to show where the faces either side of it differ in the
// image: samples whose smoothed grey values 3 px either side across the segment differ by less
// than this are not counted (a crease between two equally lit faces has no image edge).
constexpr double kMinContrastGrey = 30.0;

struct EdgeScene {
  cv::Mat grey;                                 // 8-bit sensor output
  cv::Mat part_mask;                            // 255 where the part is visible (pixel centres)
  std::vector<Eigen::Vector4d> truth_segments;  // visible model-edge pieces, px
};

// Renders `part` (stable pose 0, turned by yaw_deg, at the pallet centre) in `material`.
EdgeScene RenderPart(const std::string& part, double yaw_deg, const scenes::Material& material) {
  scenes::Scene scene = scenes::DefaultScene();
  scenes::DefaultRigOptions rig;
  rig.width_px = 256;
  rig.height_px = 256;
  rig.region_mm = 125.0;
  rig.margin_px = 4.0;
  scene.rig = scenes::DefaultRig(rig);
  scene.render.samples_per_pixel = 16;
  scene.render.seed = 7;
  scene.materials["test_material"] = material;
  // A dark pallet, so that every silhouette edge shows, and a soft light from the cameras' side
  // besides the overhead tubes, so that the front faces differ from the top faces.
  scene.pallet.material = "black";
  scenes::Light front;
  front.type = scenes::LightType::kRectangle;
  front.position_mm = Eigen::Vector3d(0, -700, 300);
  front.normal = -front.position_mm.normalized();
  front.axis = Eigen::Vector3d::UnitX();
  front.size_mm = Eigen::Vector2d(500, 300);
  front.radiance = Eigen::Vector3d::Constant(4.0);
  scene.lights.push_back(front);
  scenes::PlacedPart placed;
  placed.part = part;
  placed.yaw_deg = yaw_deg;
  placed.material = "test_material";
  scene.parts.push_back(placed);

  const scenes::ResolvedScene resolved = scenes::ResolveScene(scenes::ResolveOptions{}, scene);
  const scenes::ResolvedPart& resolved_part = resolved.parts.at(0);
  const RenderInput input = BuildRenderInput(
      scene, {{&resolved_part.part->mesh, resolved_part.world_from_part, material}});
  const Renderer renderer(input);
  const scenes::PinholeCamera& camera = scene.rig.left;
  const RenderedImage image = renderer.Render(camera, 0);

  EdgeScene result;
  result.grey = cv::Mat(image.height, image.width, CV_8UC1);
  std::copy(image.pixels.begin(), image.pixels.end(), result.grey.data);
  result.part_mask = cv::Mat::zeros(image.height, image.width, CV_8UC1);
  for (int i = 0; i < image.width * image.height; ++i) {
    if (image.instance_id[i] == 1) result.part_mask.data[i] = 255;
  }
  const GroundTruthScenes truth(input, 1);
  const scenes::InstanceFeatures features = ProjectInstanceFeatures(
      truth.Full(), resolved_part.part->wireframe, resolved_part.world_from_part, camera);
  for (const scenes::ProjectedEdge& edge : features.lines) {
    result.truth_segments.insert(
        result.truth_segments.end(), edge.segments_px.begin(), edge.segments_px.end());
  }
  return result;
}

// Canny (hysteresis thresholds 50 / 125 on the L2 Sobel gradient) on the smoothed image.
cv::Mat Smoothed(const cv::Mat& grey) {
  cv::Mat smooth;
  cv::GaussianBlur(grey, smooth, cv::Size(0, 0), kSmoothingSigmaPx);
  return smooth;
}

cv::Mat CannyEdges(const cv::Mat& smooth) {
  cv::Mat edges;
  cv::Canny(smooth, edges, 50.0, 125.0, 3, /*L2gradient=*/true);
  return edges;
}

// Distance from sub-pixel points to the nearest Canny edge pixel. cv::distanceTransform with
// DIST_LABEL_PIXEL gives, for every pixel centre, the nearest edge pixel; a point's nearest edge
// pixel is (up to the transform's exactness) the nearest of those of its four neighbouring pixel
// centres, and the distance to it is computed exactly.
class EdgeDistance {
 public:
  explicit EdgeDistance(const cv::Mat& edges) {
    cv::Mat not_edges = edges == 0;
    cv::Mat distance;
    cv::distanceTransform(
        not_edges, distance, labels_, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    double max_label = 0;
    cv::minMaxLoc(labels_, nullptr, &max_label);
    edge_of_label_.resize(static_cast<size_t>(max_label) + 1);
    for (int y = 0; y < edges.rows; ++y) {
      for (int x = 0; x < edges.cols; ++x) {
        if (edges.at<std::uint8_t>(y, x) != 0) edge_of_label_[labels_.at<int>(y, x)] = {x, y};
      }
    }
  }

  double At(const Eigen::Vector2d& point) const {
    double best = std::numeric_limits<double>::infinity();
    const int x0 = static_cast<int>(std::floor(point.x()));
    const int y0 = static_cast<int>(std::floor(point.y()));
    for (int y = y0; y <= y0 + 1; ++y) {
      for (int x = x0; x <= x0 + 1; ++x) {
        if (x < 0 || y < 0 || x >= labels_.cols || y >= labels_.rows) continue;
        const Eigen::Vector2i& edge = edge_of_label_[labels_.at<int>(y, x)];
        best = std::min(best, (edge.cast<double>() - point).norm());
      }
    }
    return best;
  }

 private:
  cv::Mat labels_;
  std::vector<Eigen::Vector2i> edge_of_label_;
};

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector4d& s) {
  const Eigen::Vector2d a = s.head<2>(), b = s.tail<2>();
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

struct Agreement {
  int truth_samples = 0;             // on the ground-truth segments, away from their ends
  int contrast_samples = 0;          // of those, with kMinContrastGrey across the edge
  int truth_samples_near_canny = 0;  // of those, within 1 px of a Canny edge pixel
  int canny_pixels_on_part = 0;
  int canny_pixels_near_truth = 0;  // within 1.5 px of a ground-truth segment
  double TruthFraction() const {
    return truth_samples_near_canny / std::max(1.0, static_cast<double>(contrast_samples));
  }
  double CannyFraction() const {
    return canny_pixels_near_truth / std::max(1.0, static_cast<double>(canny_pixels_on_part));
  }
};

Agreement Compare(const EdgeScene& scene) {
  const cv::Mat smooth = Smoothed(scene.grey);
  const cv::Mat edges = CannyEdges(smooth);
  const EdgeDistance distance(edges);
  const auto grey_at = [&](const Eigen::Vector2d& p) {
    cv::Mat patch;
    cv::getRectSubPix(smooth, cv::Size(1, 1), cv::Point2f(p.x(), p.y()), patch, CV_32F);
    return static_cast<double>(patch.at<float>(0, 0));
  };
  Agreement agreement;
  for (const Eigen::Vector4d& s : scene.truth_segments) {
    const Eigen::Vector2d a = s.head<2>(), b = s.tail<2>();
    const double length = (b - a).norm();
    const Eigen::Vector2d across = Eigen::Vector2d(a.y() - b.y(), b.x() - a.x()) / length;
    for (double t = kEndMarginPx; t <= length - kEndMarginPx; t += kSampleStepPx) {
      const Eigen::Vector2d p = a + (b - a) * (t / length);
      ++agreement.truth_samples;
      if (std::abs(grey_at(p + 3.0 * across) - grey_at(p - 3.0 * across)) < kMinContrastGrey) {
        continue;
      }
      ++agreement.contrast_samples;
      if (distance.At(p) <= 1.0) ++agreement.truth_samples_near_canny;
    }
  }
  // The reverse: Canny pixels on the part (its visible mask grown by 1 px, so the silhouette's
  // edge pixels on the pallet side count too) should lie on a ground-truth edge. 1.5 px: Canny
  // keeps whole pixels (0.5 px) next to an edge that may fall between two of them.
  cv::Mat on_part;
  cv::dilate(scene.part_mask, on_part, cv::Mat::ones(3, 3, CV_8UC1));
  for (int y = 0; y < edges.rows; ++y) {
    for (int x = 0; x < edges.cols; ++x) {
      if (edges.at<std::uint8_t>(y, x) == 0 || on_part.at<std::uint8_t>(y, x) == 0) continue;
      ++agreement.canny_pixels_on_part;
      double best = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector4d& s : scene.truth_segments) {
        best = std::min(best, DistanceToSegment(Eigen::Vector2d(x, y), s));
      }
      if (best <= 1.5) ++agreement.canny_pixels_near_truth;
    }
  }
  return agreement;
}

scenes::Material MatteGrey() {
  scenes::Material material;  // Lambert
  material.albedo = Eigen::Vector3d::Constant(0.75);
  return material;
}

TEST(EdgeTruth, GroundTruthEdgesOfAMattePartLieOnCannyEdges) {
  for (const auto& [part, yaw_deg] : std::vector<std::pair<std::string, double>>{
           {"stepped_block", 25.0}, {"slotted_block", -40.0}}) {
    const EdgeScene scene = RenderPart(part, yaw_deg, MatteGrey());
    const Agreement agreement = Compare(scene);
    std::cout << part << ": " << agreement.contrast_samples << " of " << agreement.truth_samples
              << " ground-truth samples with contrast, " << agreement.TruthFraction()
              << " of them within 1 px of Canny; " << agreement.CannyFraction() << " of "
              << agreement.canny_pixels_on_part << " Canny pixels on the part near the truth\n";
    ASSERT_GT(agreement.truth_samples, 200) << part;
    // Most of the edges show (the test cannot pass by excluding them all).
    EXPECT_GE(agreement.contrast_samples, 0.6 * agreement.truth_samples) << part;
    EXPECT_GE(agreement.TruthFraction(), 0.95)
        << part << ": " << agreement.truth_samples_near_canny << " of "
        << agreement.contrast_samples << " ground-truth samples within 1 px of a Canny edge";
    ASSERT_GT(agreement.canny_pixels_on_part, 100) << part;
    EXPECT_GE(agreement.CannyFraction(), 0.90)
        << part << ": " << agreement.canny_pixels_near_truth << " of "
        << agreement.canny_pixels_on_part << " Canny pixels on the part within 1.5 px of the truth";
  }
}

}  // namespace
}  // namespace palletlab::sim
