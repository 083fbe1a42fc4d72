#include "scenes/default_rig.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace palletlab::scenes {
namespace {

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("scenes/default_rig: DefaultRigOptions." + what);
}

// A camera at `centre_in_world` looking at the world origin, image x along the component of
// world +x perpendicular to the optical axis, y = z × x (image down).
Eigen::Isometry3d WorldFromCamLookingAtOrigin(const Eigen::Vector3d& centre_in_world) {
  const Eigen::Vector3d z_axis = (-centre_in_world).normalized();
  const Eigen::Vector3d x_axis =
      (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z_axis) * z_axis).normalized();
  const Eigen::Vector3d y_axis = z_axis.cross(x_axis);
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  world_from_cam.linear().col(0) = x_axis;
  world_from_cam.linear().col(1) = y_axis;
  world_from_cam.linear().col(2) = z_axis;
  world_from_cam.translation() = centre_in_world;
  return world_from_cam;
}

}  // namespace

void DefaultRigOptions::Check() const {
  Require(distance_mm > 0 && std::isfinite(distance_mm), "distance_mm must be positive");
  Require(baseline_mm > 0 && baseline_mm < 2 * distance_mm,
          "baseline_mm must be positive and less than 2 · distance_mm");
  Require(tilt_deg >= 0 && tilt_deg <= 80, "tilt_deg must lie in [0, 80]");
  Require(width_px > 0, "width_px must be positive");
  Require(height_px > 0, "height_px must be positive");
  Require(region_mm > 0 && std::isfinite(region_mm), "region_mm must be positive");
  Require(margin_px >= 0 && 2 * margin_px < std::min(width_px, height_px),
          "margin_px must be non-negative and leave part of the image");
}

StereoRig DefaultRig(const DefaultRigOptions& options) {
  options.Check();
  const double tilt_rad = options.tilt_deg * std::numbers::pi / 180.0;
  // The midpoint of the baseline sits on the tilted line of sight through the origin, at the
  // distance that puts each camera centre exactly distance_mm from the origin.
  const double half_baseline = 0.5 * options.baseline_mm;
  const double midpoint_distance =
      std::sqrt(options.distance_mm * options.distance_mm - half_baseline * half_baseline);
  const Eigen::Vector3d midpoint =
      midpoint_distance * Eigen::Vector3d(0.0, -std::sin(tilt_rad), std::cos(tilt_rad));

  StereoRig rig;
  for (PinholeCamera* camera : {&rig.left, &rig.right}) {
    const double side = camera == &rig.left ? -1.0 : 1.0;
    camera->width_px = options.width_px;
    camera->height_px = options.height_px;
    camera->world_from_cam =
        WorldFromCamLookingAtOrigin(midpoint + side * half_baseline * Eigen::Vector3d::UnitX());
  }

  // The largest focal length keeping every corner of the region margin_px inside both images:
  // with the principal point at the image centre, |f · x/z| ≤ W/2 − margin (pixel centres at
  // integers, image edges at −0.5 and W − 0.5).
  const double half = 0.5 * options.region_mm;
  const std::array<Eigen::Vector3d, 4> corners = {Eigen::Vector3d(-half, -half, 0),
                                                  Eigen::Vector3d(half, -half, 0),
                                                  Eigen::Vector3d(half, half, 0),
                                                  Eigen::Vector3d(-half, half, 0)};
  double focal_px = std::numeric_limits<double>::infinity();
  for (const PinholeCamera* camera : {&rig.left, &rig.right}) {
    const Eigen::Isometry3d cam_from_world = CamFromWorld(*camera);
    for (const Eigen::Vector3d& corner : corners) {
      const Eigen::Vector3d corner_in_cam = cam_from_world * corner;
      if (!(corner_in_cam.z() > 0)) {
        throw std::invalid_argument(
            "scenes/default_rig: a corner of the region lies behind a camera; reduce "
            "DefaultRigOptions.region_mm or tilt_deg");
      }
      const Eigen::Vector2d normalised = corner_in_cam.head<2>() / corner_in_cam.z();
      const double half_width = 0.5 * options.width_px - options.margin_px;
      const double half_height = 0.5 * options.height_px - options.margin_px;
      if (normalised.x() != 0) focal_px = std::min(focal_px, half_width / std::abs(normalised.x()));
      if (normalised.y() != 0)
        focal_px = std::min(focal_px, half_height / std::abs(normalised.y()));
    }
  }
  for (PinholeCamera* camera : {&rig.left, &rig.right}) {
    camera->intrinsics = Intrinsics{.fx = focal_px,
                                    .fy = focal_px,
                                    .cx = 0.5 * (options.width_px - 1),
                                    .cy = 0.5 * (options.height_px - 1)};
  }
  rig.Check();
  return rig;
}

std::ostream& operator<<(std::ostream& os, const DefaultRigOptions& options) {
  return os << "DefaultRigOptions{distance_mm=" << options.distance_mm
            << ", baseline_mm=" << options.baseline_mm << ", tilt_deg=" << options.tilt_deg
            << ", size=" << options.width_px << "x" << options.height_px
            << " px, region_mm=" << options.region_mm << ", margin_px=" << options.margin_px << "}";
}

}  // namespace palletlab::scenes
