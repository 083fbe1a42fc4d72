// A calibrated stereo rig of two pinhole cameras (thesis §4.4.3 camera matrices C_l, C_r;
// §4.5.7: two cameras without special alignment): the relative pose in OpenCV's (R, T) convention,
// epipolar geometry (E, F), rectification as cv::stereoRectify computes it, and triangulation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <ostream>

#include "scenes/pinhole_camera.h"

namespace palletlab::scenes {

struct StereoRig {
  PinholeCamera left;
  PinholeCamera right;

  // Checks both cameras, and that their centres do not coincide (no baseline).
  void Check() const;
};

// right_cam_from_left_cam: X_right = R · X_left + T, the (R, T) of cv::stereoCalibrate and
// cv::stereoRectify, T in mm.
Eigen::Isometry3d RightFromLeft(const StereoRig& rig);

// Distance between the camera centres, mm.
double BaselineMm(const StereoRig& rig);

// E = [T]× R: x_rightᵀ E x_left = 0 for undistorted normalised homogeneous points (x/z, y/z, 1).
// Scaled so that |T| = 1 (E then has singular values 1, 1, 0).
Eigen::Matrix3d EssentialMatrix(const StereoRig& rig);

// F = K_right⁻ᵀ E K_left⁻¹: u_rightᵀ F u_left = 0 for undistorted homogeneous pixels; scaled to
// unit Frobenius norm.
Eigen::Matrix3d FundamentalMatrix(const StereoRig& rig);

struct RectificationOptions {
  // cv::stereoRectify's alpha: −1 its default scaling, 0 only valid pixels visible, 1 all source
  // pixels kept, values in between interpolate.
  double alpha = -1.0;
  // cv::CALIB_ZERO_DISPARITY: both principal points equal, so points at infinity have disparity 0.
  bool zero_disparity = true;
  // Size of the rectified images, pixels; 0 keeps the size of the source images.
  int new_width_px = 0;
  int new_height_px = 0;

  void Check() const;  // alpha in [0, 1] or −1; sizes ≥ 0
};

// Output of cv::stereoRectify, with its conventions: R1 = rect_left_from_left_cam,
// R2 = rect_right_from_right_cam; P1, P2 project points of the rectified LEFT frame to rectified
// pixels (P2 carries −f·B in its last column for a horizontal rig); Q maps (u, v, disparity, 1) to
// homogeneous points in the rectified left frame, mm.
struct Rectification {
  Eigen::Matrix3d R1 = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R2 = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix<double, 3, 4> P2 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  // Regions of all-valid pixels in the rectified images: x, y, width, height (cv::Rect), pixels.
  Eigen::Vector4i valid_roi_left_px = Eigen::Vector4i::Zero();
  Eigen::Vector4i valid_roi_right_px = Eigen::Vector4i::Zero();
  int width_px = 0;  // rectified image size, pixels
  int height_px = 0;
};

// Rectification of the rig by cv::stereoRectify (both cameras must have the same image size).
Rectification StereoRectification(const StereoRig& rig, const RectificationOptions& options = {});

// A distorted pixel of `camera` → its rectified pixel, for rectifying rotation `rect_from_cam`
// (R1 or R2) and rectified projection `rect_projection` (P1 or P2); as cv::undistortPoints with
// R and P (which, like OpenCV, uses only the left 3×3 block of P). Nothing when undistortion fails
// or the point falls behind the rectified camera.
std::optional<Eigen::Vector2d> RectifyPixel(const PinholeCamera& camera,
                                            const Eigen::Matrix3d& rect_from_cam,
                                            const Eigen::Matrix<double, 3, 4>& rect_projection,
                                            const Eigen::Vector2d& pixel);

// The inverse of RectifyPixel: a rectified pixel → the distorted pixel of `camera` that sees the
// same ray (the map cv::initUndistortRectifyMap tabulates). Nothing behind the camera.
std::optional<Eigen::Vector2d> UnrectifyPixel(const PinholeCamera& camera,
                                              const Eigen::Matrix3d& rect_from_cam,
                                              const Eigen::Matrix<double, 3, 4>& rect_projection,
                                              const Eigen::Vector2d& rectified_pixel);

struct TriangulationResult {
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();  // mm
  double ray_gap_mm = 0.0;  // shortest distance between the two viewing rays
};

// Midpoint triangulation of a correspondence of distorted pixels: the point halfway between the
// closest points of the two viewing rays. Nothing when a pixel cannot be undistorted, the rays
// are parallel to 1e-12, or the closest points lie behind a camera.
std::optional<TriangulationResult> Triangulate(const StereoRig& rig,
                                               const Eigen::Vector2d& left_pixel,
                                               const Eigen::Vector2d& right_pixel);

std::ostream& operator<<(std::ostream& os, const StereoRig& rig);
std::ostream& operator<<(std::ostream& os, const RectificationOptions& options);
std::ostream& operator<<(std::ostream& os, const Rectification& rectification);
std::ostream& operator<<(std::ostream& os, const TriangulationResult& result);

}  // namespace palletlab::scenes
