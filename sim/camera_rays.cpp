#include "sim/camera_rays.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace palletlab::sim {

void CameraRayOptions::Check() const {
  const double n = 1.0 / table_step_px;
  if (!(table_step_px > 0.0) || std::abs(n - std::round(n)) > 1e-9 || n < 1.0 || n > 16.0) {
    throw std::invalid_argument("CameraRayOptions.table_step_px must be 1/n, n in [1, 16]");
  }
}

CameraRays::CameraRays(const scenes::PinholeCamera& camera, const CameraRayOptions& options)
    : camera_(camera) {
  options.Check();
  camera.Check();
  world_from_cam_rotation_ = camera.world_from_cam.linear();
  centre_in_world_ = camera.world_from_cam.translation();
  if (camera.distortion.IsZero()) return;

  // Nodes at u = −1 + i / n (one node beyond the image's half-pixel border on each side, so every
  // point of the pixel area has four neighbours).
  has_table_ = true;
  nodes_per_px_ = static_cast<int>(std::lround(1.0 / options.table_step_px));
  table_width_ = (camera.width_px + 1) * nodes_per_px_ + 1;
  table_height_ = (camera.height_px + 1) * nodes_per_px_ + 1;
  table_.assign(static_cast<size_t>(table_width_) * table_height_, Eigen::Vector2d::Zero());
  valid_.assign(table_.size(), 0);
  for (int j = 0; j < table_height_; ++j) {
    for (int i = 0; i < table_width_; ++i) {
      const Eigen::Vector2d pixel(-1.0 + static_cast<double>(i) / nodes_per_px_,
                                  -1.0 + static_cast<double>(j) / nodes_per_px_);
      const size_t k = static_cast<size_t>(j) * table_width_ + i;
      if (const auto normalised = scenes::Undistort(camera, pixel)) {
        table_[k] = *normalised;
        valid_[k] = 1;
      }
    }
  }
}

std::optional<Eigen::Vector2d> CameraRays::UndistortedNormalised(
    const Eigen::Vector2d& pixel) const {
  if (!(pixel.x() >= -0.5 && pixel.x() <= camera_.width_px - 0.5 && pixel.y() >= -0.5 &&
        pixel.y() <= camera_.height_px - 0.5)) {
    return std::nullopt;
  }
  const scenes::Intrinsics& k = camera_.intrinsics;
  if (!has_table_) {
    return Eigen::Vector2d((pixel.x() - k.cx) / k.fx, (pixel.y() - k.cy) / k.fy);
  }
  const double gx = (pixel.x() + 1.0) * nodes_per_px_;
  const double gy = (pixel.y() + 1.0) * nodes_per_px_;
  const int i = std::clamp(static_cast<int>(std::floor(gx)), 0, table_width_ - 2);
  const int j = std::clamp(static_cast<int>(std::floor(gy)), 0, table_height_ - 2);
  const double fx = gx - i;
  const double fy = gy - j;
  const size_t k00 = static_cast<size_t>(j) * table_width_ + i;
  const size_t k10 = k00 + 1;
  const size_t k01 = k00 + table_width_;
  const size_t k11 = k01 + 1;
  if (!(valid_[k00] && valid_[k10] && valid_[k01] && valid_[k11])) return std::nullopt;
  return (1 - fy) * ((1 - fx) * table_[k00] + fx * table_[k10]) +
         fy * ((1 - fx) * table_[k01] + fx * table_[k11]);
}

double MaxUndistortionTableError(const CameraRays& rays, int samples_per_axis) {
  const scenes::PinholeCamera& camera = rays.Camera();
  double max_error_px = 0.0;
  for (int j = 0; j < samples_per_axis; ++j) {
    for (int i = 0; i < samples_per_axis; ++i) {
      // Irrational-ish offsets keep the positions off the table's nodes.
      const Eigen::Vector2d pixel(-0.5 + (i + 0.318309886) * camera.width_px / samples_per_axis,
                                  -0.5 + (j + 0.707106781) * camera.height_px / samples_per_axis);
      const auto normalised = rays.UndistortedNormalised(pixel);
      if (!normalised) continue;
      const Eigen::Vector2d reprojected = scenes::PixelFromNormalised(camera, *normalised);
      max_error_px = std::max(max_error_px, (reprojected - pixel).norm());
    }
  }
  return max_error_px;
}

}  // namespace palletlab::sim
