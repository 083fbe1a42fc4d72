// The stereo geometry line and circle stereo share (thesis §4.4.3, eq. 16–18; §4.5.4, eq. 30):
// the two camera matrices C_l, C_r with the LEFT camera frame as world (so C_l = K_l [I | 0]), the
// cameras' intrinsics and distortion, viewing rays, back-projected planes of image lines, the
// angle of an image line to the epipolar lines, and the undistortion of 2-D primitives.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <ostream>

#include "recog/primitives.h"
#include "scenes/stereo_rig.h"

namespace palletlab::recog {

enum class StereoSide { kLeft, kRight };

struct StereoCameras {
  // Both cameras with world_from_cam expressed in the LEFT camera frame: left.world_from_cam is
  // the identity, right.world_from_cam = left_cam_from_right_cam. Distortion as calibrated.
  scenes::StereoRig rig;
  // The thesis's camera matrices (eq. 16): left camera frame (mm, homogeneous) → undistorted
  // pixels (homogeneous). left_projection = K_l [I | 0], right_projection = K_r [R | T].
  Eigen::Matrix<double, 3, 4> left_projection = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix<double, 3, 4> right_projection = Eigen::Matrix<double, 3, 4>::Zero();
  // Epipoles, homogeneous undistorted pixels: the image of the other camera's centre.
  Eigen::Vector3d left_epipole = Eigen::Vector3d::Zero();
  Eigen::Vector3d right_epipole = Eigen::Vector3d::Zero();
  // u_rightᵀ F u_left = 0 for undistorted homogeneous pixels (scenes::FundamentalMatrix).
  Eigen::Matrix3d fundamental = Eigen::Matrix3d::Zero();

  const scenes::PinholeCamera& Camera(StereoSide side) const {
    return side == StereoSide::kLeft ? rig.left : rig.right;
  }
  const Eigen::Matrix<double, 3, 4>& Projection(StereoSide side) const {
    return side == StereoSide::kLeft ? left_projection : right_projection;
  }
  // Camera centre in the left camera frame, mm.
  Eigen::Vector3d Centre(StereoSide side) const {
    return side == StereoSide::kLeft ? Eigen::Vector3d::Zero()
                                     : Eigen::Vector3d(rig.right.world_from_cam.translation());
  }
};

// The cameras of a calibrated rig (any world frame) re-expressed in its left camera frame.
// Throws std::invalid_argument when the rig fails StereoRig::Check.
StereoCameras StereoCamerasFromRig(const scenes::StereoRig& rig);

// The working volume (thesis §4.4.5, §4.5.6 "region of interest"): reconstructed points must lie
// at a depth (left camera z) within [min_depth_mm, max_depth_mm] and, when `use_box`, inside the
// axis-aligned box [box_min_mm, box_max_mm] of the frame box_from_left_cam maps to (e.g. the
// pallet frame: the dataset's world_from_left).
struct RegionOfInterest {
  double min_depth_mm = 100.0;  // the thesis gives no value: any reasonable working distance
  double max_depth_mm = 5000.0;
  bool use_box = false;
  Eigen::Isometry3d box_from_left_cam = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_min_mm = Eigen::Vector3d::Constant(-1e9);
  Eigen::Vector3d box_max_mm = Eigen::Vector3d::Constant(1e9);

  void Check() const;  // throws std::invalid_argument naming the field
  bool Contains(const Eigen::Vector3d& point_in_left_cam) const;
};

// Distance of an undistorted right pixel from the epipolar line of an undistorted left pixel,
// pixels.
double EpipolarDistancePx(const StereoCameras& cameras,
                          const Eigen::Vector2d& left_px,
                          const Eigen::Vector2d& right_px);

// Unit direction, in the left camera frame, of the viewing ray through an UNDISTORTED pixel.
Eigen::Vector3d RayDirection(const StereoCameras& cameras,
                             StereoSide side,
                             const Eigen::Vector2d& undistorted_px);

// The back-projected plane of the image line through two undistorted pixels (eq. 18):
// π = Cᵀ l with l = a × b; points X of the left camera frame on it satisfy π·(X, 1) = 0. The
// normal part is scaled to unit length.
Eigen::Vector4d BackProjectedPlane(const StereoCameras& cameras,
                                   StereoSide side,
                                   const Eigen::Vector2d& a_px,
                                   const Eigen::Vector2d& b_px);

// Angle between the image segment a → b (undistorted pixels) and the epipolar line through its
// midpoint, radians in [0, π/2].
double EpipolarAngleRad(const StereoCameras& cameras,
                        StereoSide side,
                        const Eigen::Vector2d& a_px,
                        const Eigen::Vector2d& b_px);

// Epipolar coordinates of a viewing ray (a spherical rectification, so it works for converging
// rigs whose epipoles lie in or near the image): `row` is the angle of the epipolar plane about
// the baseline, the same for corresponding points of both images; `column` the angle of the ray
// from the baseline direction within that plane, which falls as a point moves along +baseline in
// both views. Both radians.
struct EpipolarCoordinates {
  double row = 0.0;
  double column = 0.0;
};
EpipolarCoordinates EpipolarCoordinatesOf(const StereoCameras& cameras,
                                          StereoSide side,
                                          const Eigen::Vector2d& undistorted_px);

// Closest points of two lines p + s·u and q + t·v (u, v need not be unit): the parameters s, t
// and the gap between the closest points. Nothing when the lines are parallel (to 1e-12).
struct ClosestPoints {
  double s = 0.0;
  double t = 0.0;
  double gap = 0.0;
};
std::optional<ClosestPoints> ClosestPointsOfLines(const Eigen::Vector3d& p,
                                                  const Eigen::Vector3d& u,
                                                  const Eigen::Vector3d& q,
                                                  const Eigen::Vector3d& v);

// The 2-D primitives of one view with every coordinate undistorted (cv::undistortPoints onto
// the same K): segment end points and junctions mapped; each ellipse re-fitted
// (FitEllipseAlgebraic) to 72 of its points mapped, or kept as it was when the refit fails, so
// indices stay those of the detector. The input unchanged when the camera has no distortion. Lines
// are kept straight (their end points are mapped), which is accurate for the mild distortion of
// measuring lenses.
ImagePrimitives UndistortPrimitives(const StereoCameras& cameras,
                                    StereoSide side,
                                    const ImagePrimitives& primitives);

std::ostream& operator<<(std::ostream& os, const StereoCameras& cameras);
std::ostream& operator<<(std::ostream& os, const EpipolarCoordinates& coordinates);
std::ostream& operator<<(std::ostream& os, const RegionOfInterest& region);

}  // namespace palletlab::recog
