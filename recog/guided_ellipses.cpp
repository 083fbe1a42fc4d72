#include "recog/guided_ellipses.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "recog/circle_stereo.h"
#include "scenes/pinhole_camera.h"

namespace palletlab::recog {
namespace {

// The distances s > 0 along the ray origin + s · direction (left camera frame) at which the point
// lies in `region`: the depth limits and, with use_box, the box's slabs. Nothing when none.
std::optional<std::pair<double, double>> RangeInRegion(const RegionOfInterest& region,
                                                       const Eigen::Vector3d& origin,
                                                       const Eigen::Vector3d& direction) {
  double low = 1e-6;
  double high = std::numeric_limits<double>::infinity();
  const auto clip = [&](double start, double step, double min, double max) {
    if (std::abs(step) < 1e-12) {
      if (start < min || start > max) high = -1.0;
      return;
    }
    const double a = (min - start) / step, b = (max - start) / step;
    low = std::max(low, std::min(a, b));
    high = std::min(high, std::max(a, b));
  };
  clip(origin.z(), direction.z(), region.min_depth_mm, region.max_depth_mm);
  if (region.use_box) {
    const Eigen::Vector3d start = region.box_from_left_cam * origin;
    const Eigen::Vector3d step = region.box_from_left_cam.linear() * direction;
    for (int axis = 0; axis < 3; ++axis) {
      clip(start[axis], step[axis], region.box_min_mm[axis], region.box_max_mm[axis]);
    }
  }
  if (!(low < high) || !std::isfinite(high)) return std::nullopt;
  return std::pair<double, double>(low, high);
}

// One prediction of the sweep: the outline in view B at one distance of the circle's centre.
struct Prediction {
  double distance_mm = 0.0;
  std::vector<Eigen::Vector2d> outline_px;    // distorted pixels, in order around the ellipse
  std::vector<Eigen::Vector2d> supported_px;  // those an edge of view B supports
};

// A cone circle of view A at every distance, seen by view B. All points of the circle scale
// with its distance s from camera A's centre (ConeCircle), so in view B's frame each is
// s · direction_i + offset, with the directions computed once.
class CircleSweep {
 public:
  CircleSweep(const ConeCircle& circle,
              const Eigen::Isometry3d& b_from_a,
              const scenes::PinholeCamera& camera_b,
              int points)
      : camera_b_(camera_b), offset_(b_from_a.translation()) {
    const Eigen::Vector3d u = circle.normal.unitOrthogonal();
    const Eigen::Vector3d w = circle.normal.cross(u);
    const double radius_per_distance = 1.0 / circle.distance_per_radius;
    centre_direction_ = b_from_a.linear() * circle.centre_direction;
    for (int i = 0; i < points; ++i) {
      const double t = 2.0 * M_PI * i / points;
      directions_.push_back(
          b_from_a.linear() *
          (circle.centre_direction + radius_per_distance * (std::cos(t) * u + std::sin(t) * w)));
    }
  }

  // The outline at distance s; nothing when a point falls behind camera B.
  std::optional<std::vector<Eigen::Vector2d>> Outline(double s) const {
    std::vector<Eigen::Vector2d> outline;
    outline.reserve(directions_.size());
    for (const Eigen::Vector3d& direction : directions_) {
      const std::optional<Eigen::Vector2d> pixel =
          scenes::ProjectInCam(camera_b_, s * direction + offset_);
      if (!pixel) return std::nullopt;
      outline.push_back(*pixel);
    }
    return outline;
  }

  // How far the circle's centre moves in view B per unit of ln s, pixels: the sweep steps by
  // this, so that its predictions are evenly spaced in the image.
  double CentreSpeedPx(double s) const {
    constexpr double kRelativeStep = 1e-3;
    const auto at = [&](double d) {
      return scenes::ProjectInCam(camera_b_, d * centre_direction_ + offset_);
    };
    const std::optional<Eigen::Vector2d> a = at(s), b = at(s * (1.0 + kRelativeStep));
    if (!a || !b) return 0.0;
    return (*b - *a).norm() / kRelativeStep;
  }

 private:
  const scenes::PinholeCamera& camera_b_;
  Eigen::Vector3d offset_;
  Eigen::Vector3d centre_direction_;
  std::vector<Eigen::Vector3d> directions_;
};

// The points of `outline` with a skeleton pixel among the 3 × 3 around them whose gradient lies
// within the angle (cosine min_cos) of the outline's normal there.
std::vector<Eigen::Vector2d> Supported(const std::vector<Eigen::Vector2d>& outline,
                                       const EdgeMap& edges,
                                       double min_cos) {
  std::vector<Eigen::Vector2d> supported;
  const int n = static_cast<int>(outline.size());
  const int width = edges.skeleton.cols, height = edges.skeleton.rows;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d tangent = outline[(i + 1) % n] - outline[(i + n - 1) % n];
    const Eigen::Vector2d normal(-tangent.y(), tangent.x());
    const double normal_norm = normal.norm();
    if (!(normal_norm > 0.0)) continue;
    const int x0 = static_cast<int>(std::lround(outline[i].x()));
    const int y0 = static_cast<int>(std::lround(outline[i].y()));
    bool found = false;
    for (int y = y0 - 1; y <= y0 + 1 && !found; ++y) {
      for (int x = x0 - 1; x <= x0 + 1 && !found; ++x) {
        if (x < 0 || y < 0 || x >= width || y >= height ||
            edges.skeleton.at<std::uint8_t>(y, x) == 0) {
          continue;
        }
        const cv::Vec2f g = edges.gradient.at<cv::Vec2f>(y, x);
        const double g_norm = std::hypot(g[0], g[1]);
        found = g_norm > 0.0 &&
                std::abs(g[0] * normal.x() + g[1] * normal.y()) >= min_cos * g_norm * normal_norm;
      }
    }
    if (found) supported.push_back(outline[i]);
  }
  return supported;
}

// The best-supported prediction (most supported points; the nearest on ties) of `sweep` over
// [low, high], stepping by step_px of centre motion in view B.
std::optional<Prediction> BestPrediction(const CircleSweep& sweep,
                                         const EdgeMap& edges,
                                         double min_cos,
                                         double low,
                                         double high,
                                         double step_px) {
  std::optional<Prediction> best;
  for (double s = low; s <= high;) {
    if (const auto outline = sweep.Outline(s)) {
      std::vector<Eigen::Vector2d> supported = Supported(*outline, edges, min_cos);
      if (!best || supported.size() > best->supported_px.size()) {
        best = Prediction{s, *outline, std::move(supported)};
      }
    }
    const double speed = sweep.CentreSpeedPx(s);
    // A centre that barely moves (a ray along the baseline) is stepped by 1 % of its distance;
    // one racing across view B (a point next to camera B) by 0.01 %, which bounds the steps.
    s *= 1.0 + (speed > 0.0 ? std::clamp(step_px / speed, 1e-4, 0.01) : 0.01);
  }
  return best;
}

// The ellipse view B's edges support where `source` (view A, undistorted pixels) predicts it,
// or nothing (see the file comment).
std::optional<Ellipse2d> GuidedEllipse(const GuidedEllipseOptions& options,
                                       const EllipseOptions& ellipse_options,
                                       const StereoCameras& cameras,
                                       const RegionOfInterest& region,
                                       StereoSide side_a,
                                       const Ellipse2d& source,
                                       const EdgeMap& edges_b) {
  const StereoSide side_b = side_a == StereoSide::kLeft ? StereoSide::kRight : StereoSide::kLeft;
  const scenes::PinholeCamera& camera_a = cameras.Camera(side_a);
  const scenes::PinholeCamera& camera_b = cameras.Camera(side_b);
  const std::optional<std::array<ConeCircle, 2>> circles =
      CirclesOfCone(camera_a.intrinsics, source);
  if (!circles) return std::nullopt;
  const Eigen::Isometry3d b_from_a = camera_b.world_from_cam.inverse() * camera_a.world_from_cam;
  const double min_cos = std::cos(options.max_normal_angle_rad);
  std::optional<Prediction> best;
  for (const ConeCircle& circle : *circles) {
    const auto range = RangeInRegion(
        region, cameras.Centre(side_a), camera_a.world_from_cam.linear() * circle.centre_direction);
    if (!range) continue;
    const CircleSweep sweep(circle, b_from_a, camera_b, options.sweep_points);
    const std::optional<Prediction> coarse = BestPrediction(
        sweep, edges_b, min_cos, range->first, range->second, options.coarse_step_px);
    if (!coarse) continue;
    // The fine sweep spans the coarse steps either side of the coarse best.
    const double speed = sweep.CentreSpeedPx(coarse->distance_mm);
    const double span = speed > 0.0 ? std::min(0.05, options.coarse_step_px / speed) : 0.01;
    const std::optional<Prediction> fine = BestPrediction(sweep,
                                                          edges_b,
                                                          min_cos,
                                                          coarse->distance_mm * (1.0 - span),
                                                          coarse->distance_mm * (1.0 + span),
                                                          options.fine_step_px);
    const Prediction& candidate = fine ? *fine : *coarse;
    if (!best || candidate.supported_px.size() > best->supported_px.size()) best = candidate;
  }
  if (!best ||
      static_cast<double>(best->supported_px.size()) <
          options.min_supported_fraction * static_cast<double>(best->outline_px.size()) ||
      static_cast<int>(best->supported_px.size()) < 6) {
    return std::nullopt;
  }
  const std::optional<Ellipse2d> predicted = FitEllipseAlgebraic(best->outline_px);
  if (!predicted) return std::nullopt;
  std::optional<Ellipse2d> grown =
      GrowEllipse(ellipse_options, edges_b, *predicted, best->supported_px);
  if (!grown || !AcceptsGrownEllipse(ellipse_options, *grown) ||
      !SimilarEllipses(*grown, *predicted, options.max_prediction_error_px)) {
    return std::nullopt;
  }
  return grown;
}

// The detector's ellipses of one view, undistorted (CirclesOfCone and circle stereo take
// undistorted pixels), in the detector's order.
std::vector<Ellipse2d> Undistorted(const StereoCameras& cameras,
                                   StereoSide side,
                                   const ImagePrimitives& primitives) {
  ImagePrimitives ellipses_only;
  ellipses_only.ellipses = primitives.ellipses;
  return UndistortPrimitives(cameras, side, ellipses_only).ellipses;
}

// The ellipses of view A (undistorted) circle stereo pairs with none of view B's, largest
// first, at most max_sources_per_view.
std::vector<Ellipse2d> Sources(const GuidedEllipseOptions& options,
                               const StereoOptions& stereo,
                               const StereoCameras& cameras,
                               StereoSide side_a,
                               const std::vector<Ellipse2d>& view_a,
                               const std::vector<Ellipse2d>& view_b) {
  std::vector<Ellipse2d> sources;
  for (const Ellipse2d& source : view_a) {
    const bool paired = std::any_of(view_b.begin(), view_b.end(), [&](const Ellipse2d& other) {
      const Ellipse2d& left = side_a == StereoSide::kLeft ? source : other;
      const Ellipse2d& right = side_a == StereoSide::kLeft ? other : source;
      return ReconstructCirclePair(stereo.circles, stereo.region, cameras, left, right).has_value();
    });
    if (!paired) sources.push_back(source);
  }
  std::stable_sort(sources.begin(), sources.end(), [](const Ellipse2d& a, const Ellipse2d& b) {
    return a.semi_axes_px.x() > b.semi_axes_px.x();
  });
  if (static_cast<int>(sources.size()) > options.max_sources_per_view) {
    sources.resize(static_cast<size_t>(options.max_sources_per_view));
  }
  return sources;
}

}  // namespace

void GuidedEllipseOptions::Check() const {
  const auto require = [](bool ok, const char* field) {
    if (!ok) throw std::invalid_argument(std::string("GuidedEllipseOptions.") + field);
  };
  require(sweep_points >= 8, "sweep_points must be at least 8");
  require(coarse_step_px > 0.0 && std::isfinite(coarse_step_px), "coarse_step_px must be > 0");
  require(fine_step_px > 0.0 && fine_step_px <= coarse_step_px,
          "fine_step_px must be > 0 and at most coarse_step_px");
  require(max_normal_angle_rad > 0.0 && max_normal_angle_rad < M_PI / 2,
          "max_normal_angle_rad must be in (0, pi/2)");
  require(min_supported_fraction >= 0.0 && min_supported_fraction <= 1.0,
          "min_supported_fraction must be in [0, 1]");
  require(max_prediction_error_px > 0.0, "max_prediction_error_px must be > 0");
  require(max_sources_per_view >= 0, "max_sources_per_view must be >= 0");
}

GuidedEllipseCounts CompleteEllipsesAcrossViews(const GuidedEllipseOptions& options,
                                                const EllipseOptions& ellipse,
                                                const StereoOptions& stereo,
                                                const StereoCameras& cameras,
                                                ImagePrimitives& left,
                                                ImagePrimitives& right) {
  options.Check();
  stereo.Check();
  GuidedEllipseCounts counts;
  if (!options.enabled) return counts;
  const RegionOfInterest& region = stereo.region;
  // Both views' sources first, so that neither uses the other's added ellipses.
  const std::vector<Ellipse2d> left_undistorted = Undistorted(cameras, StereoSide::kLeft, left);
  const std::vector<Ellipse2d> right_undistorted = Undistorted(cameras, StereoSide::kRight, right);
  const std::vector<Ellipse2d> from_left =
      Sources(options, stereo, cameras, StereoSide::kLeft, left_undistorted, right_undistorted);
  const std::vector<Ellipse2d> from_right =
      Sources(options, stereo, cameras, StereoSide::kRight, right_undistorted, left_undistorted);
  const auto complete = [&](StereoSide side_a,
                            const std::vector<Ellipse2d>& sources,
                            ImagePrimitives& view_b,
                            int& added) {
    if (view_b.edges.skeleton.empty()) return;
    for (const Ellipse2d& source : sources) {
      std::optional<Ellipse2d> guided =
          GuidedEllipse(options, ellipse, cameras, region, side_a, source, view_b.edges);
      if (!guided ||
          std::any_of(view_b.ellipses.begin(), view_b.ellipses.end(), [&](const Ellipse2d& e) {
            return SimilarEllipses(e, *guided, 1.0);
          })) {
        continue;
      }
      view_b.ellipses.push_back(*std::move(guided));
      ++added;
    }
  };
  complete(StereoSide::kLeft, from_left, right, counts.added_right);
  complete(StereoSide::kRight, from_right, left, counts.added_left);
  return counts;
}

std::ostream& operator<<(std::ostream& os, const GuidedEllipseOptions& options) {
  return os << "GuidedEllipseOptions{enabled " << options.enabled << ", sweep_points "
            << options.sweep_points << ", steps " << options.coarse_step_px << "/"
            << options.fine_step_px << " px, max_normal_angle_rad " << options.max_normal_angle_rad
            << ", min_supported_fraction " << options.min_supported_fraction
            << ", max_prediction_error_px " << options.max_prediction_error_px
            << ", max_sources_per_view " << options.max_sources_per_view << "}";
}

}  // namespace palletlab::recog
