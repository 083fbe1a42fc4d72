// Primary rays of the renderer (DESIGN §4.2, thesis §4.4.3): a ray per sub-pixel sample through
// the distorted pinhole camera. A pixel's area is the unit square around its integer centre
// (DESIGN §2); a sample point in the distorted image is undistorted, then back-projected. The
// undistortion is cached as a table on a fine grid and interpolated bilinearly, because Newton
// iteration per sample would dominate the cost of a primary ray.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "scenes/pinhole_camera.h"
#include "sim/embree_scene.h"

namespace palletlab::sim {

struct CameraRayOptions {
  // Spacing of the undistortion table, px; the grid contains every integer pixel centre, so rays
  // through pixel centres are exact. 0.5 px keeps the interpolation error far below 1e-3 px for
  // the lenses of the thesis's cameras.
  double table_step_px = 0.5;

  // Throws std::invalid_argument unless table_step_px is 1/n for an integer n in [1, 16].
  void Check() const;
};

class CameraRays {
 public:
  // Builds the undistortion table of `camera` (no table without distortion: exact). Throws
  // std::invalid_argument for an invalid camera or options.
  explicit CameraRays(const scenes::PinholeCamera& camera, const CameraRayOptions& options = {});

  // Undistorted normalised coordinates (x/z, y/z) of the distorted pixel position `pixel` (px,
  // image frame of DESIGN §2), interpolated from the table. Nothing outside the image's area
  // [−0.5, W − 0.5] × [−0.5, H − 0.5] or where the lens cannot be inverted.
  std::optional<Eigen::Vector2d> UndistortedNormalised(const Eigen::Vector2d& pixel) const;

  // The world-frame ray (origin at the camera centre, mm; unit direction) through the distorted
  // pixel position `pixel`.
  // Inline: the renderer calls it for every sample, and a ray returned from another translation
  // unit reaches the caller through memory written field by field, whose reload as wider words
  // cannot be store-forwarded (a stall of some 15 cycles per camera ray).
  std::optional<Ray> RayThrough(const Eigen::Vector2d& pixel) const {
    const auto direction_in_cam = DirectionInCam(pixel);
    if (!direction_in_cam) return std::nullopt;
    Ray ray;
    ray.origin_mm = centre_in_world_;
    ray.direction = world_from_cam_rotation_ * *direction_in_cam;
    return ray;
  }

  // Unit direction in the camera frame through the distorted pixel position `pixel`.
  std::optional<Eigen::Vector3d> DirectionInCam(const Eigen::Vector2d& pixel) const {
    const auto normalised = UndistortedNormalised(pixel);
    if (!normalised) return std::nullopt;
    return Eigen::Vector3d(normalised->x(), normalised->y(), 1.0).normalized();
  }

  const scenes::PinholeCamera& Camera() const { return camera_; }

 private:
  scenes::PinholeCamera camera_;
  Eigen::Matrix3d world_from_cam_rotation_;
  Eigen::Vector3d centre_in_world_;
  bool has_table_ = false;
  int nodes_per_px_ = 2;
  int table_width_ = 0;
  int table_height_ = 0;
  std::vector<Eigen::Vector2d> table_;  // undistorted normalised point per node, row-major
  std::vector<unsigned char> valid_;    // whether the node could be undistorted
};

// The largest distance (px) between a distorted sample position and the re-projection of its
// interpolated undistortion, over a `samples_per_axis`² grid of positions covering the image
// (off the table's nodes); the accuracy of the table.
double MaxUndistortionTableError(const CameraRays& rays, int samples_per_axis);

}  // namespace palletlab::sim
