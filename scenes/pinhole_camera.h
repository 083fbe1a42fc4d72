// The pinhole camera with OpenCV's 5-coefficient lens distortion (DESIGN §2): projection of world
// points to pixels, undistortion, back-projection of a pixel to a viewing ray, and the 3×4
// projection matrix P = K [R | t], which is the thesis's camera matrix C (thesis §4.4.3, eq. 16).
// Hand-written rather than wrapping cv::projectPoints / cv::undistortPoints: the renderer calls
// these per sample, in double precision, without cv::Mat overhead; tests compare them to OpenCV.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <ostream>

namespace palletlab::scenes {

// Pinhole intrinsics in pixels. Pixel centres lie at integer coordinates; (0, 0) is the centre of
// the top-left pixel, so the image centre of a W × H image is ((W − 1)/2, (H − 1)/2).
struct Intrinsics {
  double fx = 1000.0;  // focal length along x, pixels
  double fy = 1000.0;  // focal length along y, pixels
  double cx = 255.5;   // principal point x, pixels
  double cy = 255.5;   // principal point y, pixels
};

// OpenCV's distortion model (k1, k2, p1, p2, k3), acting on normalised coordinates (x/z, y/z):
//   r² = x² + y²,  radial = 1 + k1 r² + k2 r⁴ + k3 r⁶
//   x' = x·radial + 2 p1 x y + p2 (r² + 2x²),  y' = y·radial + p1 (r² + 2y²) + 2 p2 x y
struct Distortion {
  double k1 = 0.0;  // radial, r²
  double k2 = 0.0;  // radial, r⁴
  double p1 = 0.0;  // tangential
  double p2 = 0.0;  // tangential
  double k3 = 0.0;  // radial, r⁶

  bool IsZero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

struct PinholeCamera {
  int width_px = 512;   // image width, pixels
  int height_px = 512;  // image height, pixels
  Intrinsics intrinsics;
  Distortion distortion;
  // Pose of the camera frame (OpenCV: x right, y down, z forward) in the world frame, mm.
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();

  // Throws std::invalid_argument naming the field: non-positive size or focal length, non-finite
  // numbers, or a world_from_cam whose linear part is not a rotation (to 1e-9).
  void Check() const;
};

// A viewing ray: all world points origin + s · direction, s > 0, project to the same pixel.
struct ViewingRay {
  Eigen::Vector3d origin_in_world = Eigen::Vector3d::Zero();      // camera centre, mm
  Eigen::Vector3d direction_in_world = Eigen::Vector3d::UnitZ();  // unit vector
};

struct UndistortOptions {
  int max_iterations = 50;  // Newton steps before giving up
  // Convergence when |Distort(x) − x_distorted| ≤ tolerance · max(1, |x_distorted|), normalised
  // units; 1e-14 is about 1e-11 px at f = 1000 px.
  double tolerance = 1e-14;

  void Check() const;  // throws std::invalid_argument for max_iterations < 1 or tolerance ≤ 0
};

// The camera matrix K (pixels).
Eigen::Matrix3d CameraMatrix(const Intrinsics& intrinsics);

// cam_from_world = world_from_cam⁻¹.
Eigen::Isometry3d CamFromWorld(const PinholeCamera& camera);

// Camera centre in the world frame, mm.
Eigen::Vector3d CentreInWorld(const PinholeCamera& camera);

// Undistorted normalised coordinates (x/z, y/z) → distorted normalised coordinates (OpenCV model).
Eigen::Vector2d Distort(const Distortion& distortion, const Eigen::Vector2d& normalised);

// 2×2 Jacobian of Distort with respect to the undistorted normalised point.
Eigen::Matrix2d DistortJacobian(const Distortion& distortion, const Eigen::Vector2d& normalised);

// Inverse of Distort by damped Newton iteration, started at the distorted point. Nothing when the
// iteration does not reach options.tolerance, or when it converges beyond the fold of a strongly
// distorting lens (Jacobian determinant ≤ 0), where Distort is no longer one to one.
std::optional<Eigen::Vector2d> UndistortNormalised(const Distortion& distortion,
                                                   const Eigen::Vector2d& distorted_normalised,
                                                   const UndistortOptions& options = {});

// Distorted pixel → undistorted normalised point (x/z, y/z) in the camera frame; see
// UndistortNormalised for when nothing is returned.
std::optional<Eigen::Vector2d> Undistort(const PinholeCamera& camera,
                                         const Eigen::Vector2d& pixel,
                                         const UndistortOptions& options = {});

// Undistorted normalised point → distorted pixel.
Eigen::Vector2d PixelFromNormalised(const PinholeCamera& camera, const Eigen::Vector2d& normalised);

// A point in the camera frame (mm) → distorted pixel, as cv::projectPoints. Nothing for points on
// or behind the camera plane (z ≤ 0). The pixel may lie outside the image; see IsInImage.
std::optional<Eigen::Vector2d> ProjectInCam(const PinholeCamera& camera,
                                            const Eigen::Vector3d& point_in_cam);

// A point in the world frame (mm) → distorted pixel; nothing behind the camera.
std::optional<Eigen::Vector2d> Project(const PinholeCamera& camera,
                                       const Eigen::Vector3d& point_in_world);

// True when the pixel lies on the image: −0.5 ≤ u ≤ width − 0.5, likewise for v.
bool IsInImage(const PinholeCamera& camera, const Eigen::Vector2d& pixel);

// The viewing ray through a (distorted) pixel, undistorting it; nothing when undistortion fails.
std::optional<ViewingRay> BackProjectRay(const PinholeCamera& camera,
                                         const Eigen::Vector2d& pixel,
                                         const UndistortOptions& options = {});

// P = K [R | t] with cam_from_world = [R | t]: world point (mm, homogeneous) → undistorted pixel
// (homogeneous). Ignores the distortion; the thesis's camera matrix C (§4.4.3).
Eigen::Matrix<double, 3, 4> ProjectionMatrix(const PinholeCamera& camera);

std::ostream& operator<<(std::ostream& os, const Intrinsics& intrinsics);
std::ostream& operator<<(std::ostream& os, const Distortion& distortion);
std::ostream& operator<<(std::ostream& os, const PinholeCamera& camera);
std::ostream& operator<<(std::ostream& os, const ViewingRay& ray);
std::ostream& operator<<(std::ostream& os, const UndistortOptions& options);

}  // namespace palletlab::scenes
