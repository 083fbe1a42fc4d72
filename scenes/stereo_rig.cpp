#include "scenes/stereo_rig.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>
#include <string>

namespace palletlab::scenes {
namespace {

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("scenes/stereo_rig: " + what);
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d skew;
  skew << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return skew;
}

cv::Mat DistortionCoefficients(const Distortion& d) {
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

const Eigen::IOFormat kRowFormat(Eigen::FullPrecision, 0, ", ", "; ", "", "", "[", "]");

}  // namespace

void StereoRig::Check() const {
  left.Check();
  right.Check();
  Require(BaselineMm(*this) > 0, "StereoRig: left and right camera centres coincide");
}

void RectificationOptions::Check() const {
  Require(alpha == -1.0 || (alpha >= 0.0 && alpha <= 1.0),
          "RectificationOptions.alpha must be -1 or in [0, 1]");
  Require(new_width_px >= 0, "RectificationOptions.new_width_px must not be negative");
  Require(new_height_px >= 0, "RectificationOptions.new_height_px must not be negative");
}

Eigen::Isometry3d RightFromLeft(const StereoRig& rig) {
  return CamFromWorld(rig.right) * rig.left.world_from_cam;
}

double BaselineMm(const StereoRig& rig) {
  return (CentreInWorld(rig.right) - CentreInWorld(rig.left)).norm();
}

Eigen::Matrix3d EssentialMatrix(const StereoRig& rig) {
  rig.Check();
  const Eigen::Isometry3d right_from_left = RightFromLeft(rig);
  return Skew(right_from_left.translation().normalized()) * right_from_left.linear();
}

Eigen::Matrix3d FundamentalMatrix(const StereoRig& rig) {
  const Eigen::Matrix3d fundamental = CameraMatrix(rig.right.intrinsics).inverse().transpose() *
                                      EssentialMatrix(rig) *
                                      CameraMatrix(rig.left.intrinsics).inverse();
  return fundamental / fundamental.norm();
}

Rectification StereoRectification(const StereoRig& rig, const RectificationOptions& options) {
  options.Check();
  rig.Check();
  Require(rig.left.width_px == rig.right.width_px && rig.left.height_px == rig.right.height_px,
          "StereoRectification: left and right images must have the same size");
  cv::Mat k1, k2, rotation, translation;
  cv::eigen2cv(CameraMatrix(rig.left.intrinsics), k1);
  cv::eigen2cv(CameraMatrix(rig.right.intrinsics), k2);
  const Eigen::Isometry3d right_from_left = RightFromLeft(rig);
  cv::eigen2cv(Eigen::Matrix3d(right_from_left.linear()), rotation);
  cv::eigen2cv(Eigen::Vector3d(right_from_left.translation()), translation);
  const cv::Size new_size(options.new_width_px, options.new_height_px);
  cv::Mat r1, r2, p1, p2, q;
  cv::Rect roi1, roi2;
  cv::stereoRectify(k1,
                    DistortionCoefficients(rig.left.distortion),
                    k2,
                    DistortionCoefficients(rig.right.distortion),
                    cv::Size(rig.left.width_px, rig.left.height_px),
                    rotation,
                    translation,
                    r1,
                    r2,
                    p1,
                    p2,
                    q,
                    options.zero_disparity ? cv::CALIB_ZERO_DISPARITY : 0,
                    options.alpha,
                    new_size,
                    &roi1,
                    &roi2);
  Rectification rectification;
  cv::cv2eigen(r1, rectification.R1);
  cv::cv2eigen(r2, rectification.R2);
  cv::cv2eigen(p1, rectification.P1);
  cv::cv2eigen(p2, rectification.P2);
  cv::cv2eigen(q, rectification.Q);
  rectification.valid_roi_left_px << roi1.x, roi1.y, roi1.width, roi1.height;
  rectification.valid_roi_right_px << roi2.x, roi2.y, roi2.width, roi2.height;
  rectification.width_px = new_size.width > 0 ? new_size.width : rig.left.width_px;
  rectification.height_px = new_size.height > 0 ? new_size.height : rig.left.height_px;
  return rectification;
}

std::optional<Eigen::Vector2d> RectifyPixel(const PinholeCamera& camera,
                                            const Eigen::Matrix3d& rect_from_cam,
                                            const Eigen::Matrix<double, 3, 4>& rect_projection,
                                            const Eigen::Vector2d& pixel) {
  const std::optional<Eigen::Vector2d> normalised = Undistort(camera, pixel);
  if (!normalised) return std::nullopt;
  const Eigen::Vector3d in_rect =
      rect_projection.leftCols<3>() * (rect_from_cam * normalised->homogeneous());
  if (!(in_rect.z() > 0)) return std::nullopt;
  return in_rect.hnormalized();
}

std::optional<Eigen::Vector2d> UnrectifyPixel(const PinholeCamera& camera,
                                              const Eigen::Matrix3d& rect_from_cam,
                                              const Eigen::Matrix<double, 3, 4>& rect_projection,
                                              const Eigen::Vector2d& rectified_pixel) {
  const Eigen::Vector3d direction_in_cam =
      rect_from_cam.transpose() *
      (rect_projection.leftCols<3>().inverse() * rectified_pixel.homogeneous());
  return ProjectInCam(camera, direction_in_cam);
}

std::optional<TriangulationResult> Triangulate(const StereoRig& rig,
                                               const Eigen::Vector2d& left_pixel,
                                               const Eigen::Vector2d& right_pixel) {
  const std::optional<ViewingRay> left = BackProjectRay(rig.left, left_pixel);
  const std::optional<ViewingRay> right = BackProjectRay(rig.right, right_pixel);
  if (!left || !right) return std::nullopt;
  // Closest points o_l + s d_l and o_r + t d_r of two lines with unit directions.
  const Eigen::Vector3d& d_l = left->direction_in_world;
  const Eigen::Vector3d& d_r = right->direction_in_world;
  const Eigen::Vector3d offset = left->origin_in_world - right->origin_in_world;
  const double cos_angle = d_l.dot(d_r);
  const double sin2_angle = 1.0 - cos_angle * cos_angle;
  if (sin2_angle < 1e-12) return std::nullopt;
  const double along_left = d_l.dot(offset), along_right = d_r.dot(offset);
  const double s = (cos_angle * along_right - along_left) / sin2_angle;
  const double t = (along_right - cos_angle * along_left) / sin2_angle;
  if (s <= 0 || t <= 0) return std::nullopt;
  const Eigen::Vector3d on_left = left->origin_in_world + s * d_l;
  const Eigen::Vector3d on_right = right->origin_in_world + t * d_r;
  return TriangulationResult{0.5 * (on_left + on_right), (on_left - on_right).norm()};
}

std::ostream& operator<<(std::ostream& os, const StereoRig& rig) {
  return os << "StereoRig{left=" << rig.left << ", right=" << rig.right << "}";
}

std::ostream& operator<<(std::ostream& os, const RectificationOptions& options) {
  return os << "RectificationOptions{alpha=" << options.alpha
            << ", zero_disparity=" << options.zero_disparity
            << ", new_size=" << options.new_width_px << "x" << options.new_height_px << "}";
}

std::ostream& operator<<(std::ostream& os, const Rectification& r) {
  return os << "Rectification{" << r.width_px << "x" << r.height_px
            << " px, R1=" << r.R1.format(kRowFormat) << ", R2=" << r.R2.format(kRowFormat)
            << ", P1=" << r.P1.format(kRowFormat) << ", P2=" << r.P2.format(kRowFormat)
            << ", Q=" << r.Q.format(kRowFormat)
            << ", valid_roi_left_px=" << r.valid_roi_left_px.transpose().format(kRowFormat)
            << ", valid_roi_right_px=" << r.valid_roi_right_px.transpose().format(kRowFormat)
            << "}";
}

std::ostream& operator<<(std::ostream& os, const TriangulationResult& result) {
  return os << "TriangulationResult{point_in_world="
            << result.point_in_world.transpose().format(kRowFormat)
            << ", ray_gap_mm=" << result.ray_gap_mm << "}";
}

}  // namespace palletlab::scenes
