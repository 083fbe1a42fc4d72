#include "scenes/pinhole_camera.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace palletlab::scenes {
namespace {

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("scenes/pinhole_camera: " + what);
}

bool IsFinite(double value) { return std::isfinite(value); }

const Eigen::IOFormat kRowFormat(Eigen::FullPrecision, 0, ", ", "; ", "", "", "[", "]");

}  // namespace

void UndistortOptions::Check() const {
  Require(max_iterations >= 1, "UndistortOptions.max_iterations must be at least 1");
  Require(tolerance > 0 && IsFinite(tolerance), "UndistortOptions.tolerance must be positive");
}

void PinholeCamera::Check() const {
  // The upper bound keeps a typo (40000 for 4000) from ending in an allocation failure: a side of
  // 16384 px is already 1 GiB per float image of the renderer, beyond any machine-vision camera.
  constexpr int kMaxSidePx = 16384;
  Require(width_px > 0 && width_px <= kMaxSidePx,
          "PinholeCamera.width_px must lie in [1, " + std::to_string(kMaxSidePx) + "]");
  Require(height_px > 0 && height_px <= kMaxSidePx,
          "PinholeCamera.height_px must lie in [1, " + std::to_string(kMaxSidePx) + "]");
  Require(intrinsics.fx > 0 && IsFinite(intrinsics.fx),
          "PinholeCamera.intrinsics.fx must be positive");
  Require(intrinsics.fy > 0 && IsFinite(intrinsics.fy),
          "PinholeCamera.intrinsics.fy must be positive");
  Require(IsFinite(intrinsics.cx), "PinholeCamera.intrinsics.cx must be finite");
  Require(IsFinite(intrinsics.cy), "PinholeCamera.intrinsics.cy must be finite");
  Require(IsFinite(distortion.k1) && IsFinite(distortion.k2) && IsFinite(distortion.p1) &&
              IsFinite(distortion.p2) && IsFinite(distortion.k3),
          "PinholeCamera.distortion must be finite");
  Require(world_from_cam.matrix().allFinite(), "PinholeCamera.world_from_cam must be finite");
  const Eigen::Matrix3d rotation = world_from_cam.linear();
  Require((rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <=
                  1e-9 &&
              rotation.determinant() > 0,
          "PinholeCamera.world_from_cam must be a rigid transform (rotation to 1e-9)");
}

Eigen::Matrix3d CameraMatrix(const Intrinsics& intrinsics) {
  Eigen::Matrix3d camera_matrix;
  camera_matrix << intrinsics.fx, 0, intrinsics.cx, 0, intrinsics.fy, intrinsics.cy, 0, 0, 1;
  return camera_matrix;
}

Eigen::Isometry3d CamFromWorld(const PinholeCamera& camera) {
  return camera.world_from_cam.inverse();
}

Eigen::Vector3d CentreInWorld(const PinholeCamera& camera) {
  return camera.world_from_cam.translation();
}

Eigen::Vector2d Distort(const Distortion& d, const Eigen::Vector2d& normalised) {
  const double x = normalised.x(), y = normalised.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
          y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y};
}

Eigen::Matrix2d DistortJacobian(const Distortion& d, const Eigen::Vector2d& normalised) {
  const double x = normalised.x(), y = normalised.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const double radial_by_r2 = d.k1 + r2 * (2 * d.k2 + 3 * r2 * d.k3);
  const double cross = 2 * x * y * radial_by_r2 + 2 * d.p1 * x + 2 * d.p2 * y;
  Eigen::Matrix2d jacobian;
  jacobian << radial + 2 * x * x * radial_by_r2 + 2 * d.p1 * y + 6 * d.p2 * x, cross, cross,
      radial + 2 * y * y * radial_by_r2 + 6 * d.p1 * y + 2 * d.p2 * x;
  return jacobian;
}

std::optional<Eigen::Vector2d> UndistortNormalised(const Distortion& distortion,
                                                   const Eigen::Vector2d& distorted_normalised,
                                                   const UndistortOptions& options) {
  options.Check();
  if (!distorted_normalised.allFinite()) return std::nullopt;
  if (distortion.IsZero()) return distorted_normalised;
  // Newton's method rather than OpenCV's fixed-point iteration: it converges quadratically, to
  // rounding error, and also where the fixed point iteration diverges (strong barrel distortion).
  const double tolerance = options.tolerance * std::max(1.0, distorted_normalised.norm());
  Eigen::Vector2d point = distorted_normalised;
  Eigen::Vector2d residual = Distort(distortion, point) - distorted_normalised;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (residual.norm() <= tolerance) {
      // A solution beyond the fold (where the lens model turns back on itself) is not the one
      // that the lens images there.
      if (DistortJacobian(distortion, point).determinant() <= 0) return std::nullopt;
      return point;
    }
    const Eigen::Matrix2d jacobian = DistortJacobian(distortion, point);
    if (!(std::abs(jacobian.determinant()) > 1e-300)) return std::nullopt;
    const Eigen::Vector2d step = -jacobian.inverse() * residual;
    // Halve the step until the residual decreases, so a far start cannot jump across the fold.
    double scale = 1.0;
    bool decreased = false;
    for (int halving = 0; halving < 40 && !decreased; ++halving, scale *= 0.5) {
      const Eigen::Vector2d candidate = point + scale * step;
      const Eigen::Vector2d candidate_residual =
          Distort(distortion, candidate) - distorted_normalised;
      if (candidate_residual.norm() < residual.norm()) {
        point = candidate;
        residual = candidate_residual;
        decreased = true;
      }
    }
    if (!decreased) return std::nullopt;
  }
  if (residual.norm() <= tolerance && DistortJacobian(distortion, point).determinant() > 0) {
    return point;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> Undistort(const PinholeCamera& camera,
                                         const Eigen::Vector2d& pixel,
                                         const UndistortOptions& options) {
  const Intrinsics& k = camera.intrinsics;
  const Eigen::Vector2d distorted((pixel.x() - k.cx) / k.fx, (pixel.y() - k.cy) / k.fy);
  return UndistortNormalised(camera.distortion, distorted, options);
}

Eigen::Vector2d PixelFromNormalised(const PinholeCamera& camera,
                                    const Eigen::Vector2d& normalised) {
  const Eigen::Vector2d distorted = Distort(camera.distortion, normalised);
  const Intrinsics& k = camera.intrinsics;
  return {k.fx * distorted.x() + k.cx, k.fy * distorted.y() + k.cy};
}

std::optional<Eigen::Vector2d> ProjectInCam(const PinholeCamera& camera,
                                            const Eigen::Vector3d& point_in_cam) {
  if (!(point_in_cam.z() > 0)) return std::nullopt;
  return PixelFromNormalised(camera, point_in_cam.head<2>() / point_in_cam.z());
}

std::optional<Eigen::Vector2d> Project(const PinholeCamera& camera,
                                       const Eigen::Vector3d& point_in_world) {
  // world_from_cam⁻¹ · p = Rᵀ (p − t), without forming the inverse transform.
  const Eigen::Vector3d point_in_cam = camera.world_from_cam.linear().transpose() *
                                       (point_in_world - camera.world_from_cam.translation());
  return ProjectInCam(camera, point_in_cam);
}

bool IsInImage(const PinholeCamera& camera, const Eigen::Vector2d& pixel) {
  return pixel.x() >= -0.5 && pixel.x() <= camera.width_px - 0.5 && pixel.y() >= -0.5 &&
         pixel.y() <= camera.height_px - 0.5;
}

std::optional<ViewingRay> BackProjectRay(const PinholeCamera& camera,
                                         const Eigen::Vector2d& pixel,
                                         const UndistortOptions& options) {
  const std::optional<Eigen::Vector2d> normalised = Undistort(camera, pixel, options);
  if (!normalised) return std::nullopt;
  const Eigen::Vector3d direction_in_cam = Eigen::Vector3d(normalised->x(), normalised->y(), 1.0);
  return ViewingRay{camera.world_from_cam.translation(),
                    (camera.world_from_cam.linear() * direction_in_cam).normalized()};
}

Eigen::Matrix<double, 3, 4> ProjectionMatrix(const PinholeCamera& camera) {
  const Eigen::Isometry3d cam_from_world = CamFromWorld(camera);
  return CameraMatrix(camera.intrinsics) * cam_from_world.matrix().topRows<3>();
}

std::ostream& operator<<(std::ostream& os, const Intrinsics& intrinsics) {
  return os << "Intrinsics{fx=" << intrinsics.fx << ", fy=" << intrinsics.fy
            << ", cx=" << intrinsics.cx << ", cy=" << intrinsics.cy << "}";
}

std::ostream& operator<<(std::ostream& os, const Distortion& distortion) {
  return os << "Distortion{k1=" << distortion.k1 << ", k2=" << distortion.k2
            << ", p1=" << distortion.p1 << ", p2=" << distortion.p2 << ", k3=" << distortion.k3
            << "}";
}

std::ostream& operator<<(std::ostream& os, const PinholeCamera& camera) {
  return os << "PinholeCamera{" << camera.width_px << "x" << camera.height_px << " px, "
            << camera.intrinsics << ", " << camera.distortion
            << ", world_from_cam=" << camera.world_from_cam.matrix().topRows<3>().format(kRowFormat)
            << "}";
}

std::ostream& operator<<(std::ostream& os, const ViewingRay& ray) {
  return os << "ViewingRay{origin_in_world=" << ray.origin_in_world.transpose().format(kRowFormat)
            << ", direction_in_world=" << ray.direction_in_world.transpose().format(kRowFormat)
            << "}";
}

std::ostream& operator<<(std::ostream& os, const UndistortOptions& options) {
  return os << "UndistortOptions{max_iterations=" << options.max_iterations
            << ", tolerance=" << options.tolerance << "}";
}

}  // namespace palletlab::scenes
