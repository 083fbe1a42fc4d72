// Synthetic truth for the stereo tests: the default rig re-expressed in its left camera frame,
// exact image segments (with polarity) and ellipses of known 3-D segments and circles.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <optional>
#include <random>

#include "recog/ellipse_fit.h"
#include "recog/line_fit.h"
#include "recog/stereo_geometry.h"
#include "scenes/default_rig.h"

namespace palletlab::recog::testing {

inline StereoCameras DefaultCameras() { return StereoCamerasFromRig(scenes::DefaultRig()); }

// The world (pallet) frame in the left camera frame, so tests can place things on the pallet.
inline Eigen::Isometry3d LeftFromWorld() { return scenes::CamFromWorld(scenes::DefaultRig().left); }

// A 3-D circle in the left camera frame.
struct TrueCircle {
  Eigen::Vector3d centre;
  Eigen::Vector3d normal;
  double radius;
};

// A circle of `radius` centred at `centre_in_world` (pallet frame, mm), its normal turned from
// vertical by `tilt_rad` about `axis_in_world`, in the left camera frame of the default rig.
inline TrueCircle TiltedCircleOnPallet(const Eigen::Vector3d& centre_in_world,
                                       double tilt_rad,
                                       const Eigen::Vector3d& axis_in_world,
                                       double radius) {
  const Eigen::Isometry3d left_from_world = LeftFromWorld();
  const Eigen::Vector3d normal_in_world =
      Eigen::AngleAxisd(tilt_rad, axis_in_world.normalized()) * Eigen::Vector3d::UnitZ();
  return {left_from_world * centre_in_world, left_from_world.linear() * normal_in_world, radius};
}

inline Eigen::Vector2d ProjectExact(const StereoCameras& cameras,
                                    StereoSide side,
                                    const Eigen::Vector3d& point_in_left) {
  return (cameras.Projection(side) * point_in_left.homogeneous()).hnormalized();
}

// The image of the 3-D segment a → b with the polarity of an edge whose bright side lies towards
// `bright` (a point beside the edge, left camera frame).
inline LineSegment2d ProjectSegment(const StereoCameras& cameras,
                                    StereoSide side,
                                    const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& bright) {
  LineSegment2d segment;
  segment.start_px = ProjectExact(cameras, side, a);
  segment.end_px = ProjectExact(cameras, side, b);
  const Eigen::Vector2d d = segment.end_px - segment.start_px;
  const Eigen::Vector2d v = ProjectExact(cameras, side, bright) - segment.start_px;
  segment.polarity = d.x() * v.y() - d.y() * v.x() > 0 ? 1 : -1;
  return segment;
}

// The image ellipse of a 3-D circle (left camera frame): the conic H⁻ᵀ diag(1, 1, −r²) H⁻¹ of
// the plane-to-image homography H.
inline Ellipse2d ProjectCircle(const StereoCameras& cameras,
                               StereoSide side,
                               const Eigen::Vector3d& centre,
                               const Eigen::Vector3d& normal,
                               double radius) {
  const Eigen::Vector3d u = normal.normalized().unitOrthogonal();
  const Eigen::Vector3d v = normal.normalized().cross(u);
  Eigen::Matrix<double, 4, 3> plane_to_space = Eigen::Matrix<double, 4, 3>::Zero();
  plane_to_space.block<3, 1>(0, 0) = u;
  plane_to_space.block<3, 1>(0, 1) = v;
  plane_to_space.block<3, 1>(0, 2) = centre;
  plane_to_space(3, 2) = 1.0;
  const Eigen::Matrix3d h = cameras.Projection(side) * plane_to_space;
  const Eigen::Matrix3d h_inv = h.inverse();
  const Eigen::Matrix3d circle = Eigen::Vector3d(1, 1, -radius * radius).asDiagonal();
  const Eigen::Matrix3d m = h_inv.transpose() * circle * h_inv;
  Eigen::Matrix<double, 6, 1> conic;
  conic << m(0, 0), 2 * m(0, 1), m(1, 1), 2 * m(0, 2), 2 * m(1, 2), m(2, 2);
  return EllipseFromConic(conic).value();
}

// The ellipse of the same circle refitted to `count` points of its image with Gaussian noise of
// `sigma_px` (fixed seed), as a detector would report it.
inline Ellipse2d NoisyEllipse(const Ellipse2d& exact, double sigma_px, int count, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, sigma_px);
  std::vector<Eigen::Vector2d> points;
  const double c = std::cos(exact.angle_rad), s = std::sin(exact.angle_rad);
  for (int i = 0; i < count; ++i) {
    const double t = 2.0 * M_PI * i / count;
    const double x = exact.semi_axes_px.x() * std::cos(t), y = exact.semi_axes_px.y() * std::sin(t);
    points.push_back(exact.centre_px + Eigen::Vector2d(c * x - s * y, s * x + c * y) +
                     Eigen::Vector2d(noise(random), noise(random)));
  }
  return FitEllipseAlgebraic(points).value();
}

}  // namespace palletlab::recog::testing
