#include "recog/stereo_geometry.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>
#include <vector>

namespace palletlab::recog {
namespace {

Eigen::Vector3d Homogeneous(const Eigen::Vector2d& p) { return Eigen::Vector3d(p.x(), p.y(), 1.0); }

// Orthonormal frame of the spherical rectification: the baseline, and two axes perpendicular to
// it, `forward` the left optical axis made perpendicular, `down` completing a right-handed frame.
struct BaselineFrame {
  Eigen::Vector3d baseline;
  Eigen::Vector3d forward;
  Eigen::Vector3d down;
};

BaselineFrame BaselineFrameOf(const StereoCameras& cameras) {
  BaselineFrame frame;
  frame.baseline = cameras.Centre(StereoSide::kRight).normalized();
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  forward -= forward.dot(frame.baseline) * frame.baseline;
  if (forward.norm() < 1e-9) {  // baseline along the optical axis: any perpendicular will do
    forward = frame.baseline.unitOrthogonal();
  }
  frame.forward = forward.normalized();
  frame.down = frame.forward.cross(frame.baseline);
  return frame;
}

std::vector<cv::Point2d> UndistortPixels(const scenes::PinholeCamera& camera,
                                         const std::vector<cv::Point2d>& pixels) {
  if (pixels.empty()) return {};
  cv::Mat k;
  cv::eigen2cv(scenes::CameraMatrix(camera.intrinsics), k);
  const cv::Mat distortion = (cv::Mat_<double>(1, 5) << camera.distortion.k1,
                              camera.distortion.k2,
                              camera.distortion.p1,
                              camera.distortion.p2,
                              camera.distortion.k3);
  std::vector<cv::Point2d> undistorted;
  cv::undistortPoints(pixels,
                      undistorted,
                      k,
                      distortion,
                      cv::noArray(),
                      k,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  return undistorted;
}

}  // namespace

StereoCameras StereoCamerasFromRig(const scenes::StereoRig& rig) {
  rig.Check();
  StereoCameras cameras;
  cameras.rig = rig;
  cameras.rig.left.world_from_cam = Eigen::Isometry3d::Identity();
  cameras.rig.right.world_from_cam = scenes::RightFromLeft(rig).inverse();
  cameras.left_projection = scenes::ProjectionMatrix(cameras.rig.left);
  cameras.right_projection = scenes::ProjectionMatrix(cameras.rig.right);
  cameras.left_epipole = cameras.left_projection * cameras.Centre(StereoSide::kRight).homogeneous();
  cameras.right_epipole = cameras.right_projection * Eigen::Vector4d(0, 0, 0, 1);
  cameras.fundamental = scenes::FundamentalMatrix(cameras.rig);
  return cameras;
}

void RegionOfInterest::Check() const {
  if (!(min_depth_mm >= 0.0 && max_depth_mm > min_depth_mm)) {
    throw std::invalid_argument(
        "RegionOfInterest.min_depth_mm/max_depth_mm must satisfy 0 <= min < max");
  }
  if (use_box && !(box_min_mm.array() < box_max_mm.array()).all()) {
    throw std::invalid_argument("RegionOfInterest.box_min_mm must lie below box_max_mm");
  }
}

bool RegionOfInterest::Contains(const Eigen::Vector3d& point_in_left_cam) const {
  if (!(point_in_left_cam.z() >= min_depth_mm && point_in_left_cam.z() <= max_depth_mm)) {
    return false;
  }
  if (!use_box) return true;
  const Eigen::Vector3d p = box_from_left_cam * point_in_left_cam;
  return (p.array() >= box_min_mm.array()).all() && (p.array() <= box_max_mm.array()).all();
}

double EpipolarDistancePx(const StereoCameras& cameras,
                          const Eigen::Vector2d& left_px,
                          const Eigen::Vector2d& right_px) {
  const Eigen::Vector3d line = cameras.fundamental * Homogeneous(left_px);
  return std::abs(line.dot(Homogeneous(right_px))) / line.head<2>().norm();
}

Eigen::Vector3d RayDirection(const StereoCameras& cameras,
                             StereoSide side,
                             const Eigen::Vector2d& undistorted_px) {
  const scenes::PinholeCamera& camera = cameras.Camera(side);
  const scenes::Intrinsics& k = camera.intrinsics;
  const Eigen::Vector3d in_cam(
      (undistorted_px.x() - k.cx) / k.fx, (undistorted_px.y() - k.cy) / k.fy, 1.0);
  return (camera.world_from_cam.linear() * in_cam).normalized();
}

Eigen::Vector4d BackProjectedPlane(const StereoCameras& cameras,
                                   StereoSide side,
                                   const Eigen::Vector2d& a_px,
                                   const Eigen::Vector2d& b_px) {
  const Eigen::Vector3d line = Homogeneous(a_px).cross(Homogeneous(b_px));
  const Eigen::Vector4d plane = cameras.Projection(side).transpose() * line;
  return plane / plane.head<3>().norm();
}

double EpipolarAngleRad(const StereoCameras& cameras,
                        StereoSide side,
                        const Eigen::Vector2d& a_px,
                        const Eigen::Vector2d& b_px) {
  const Eigen::Vector3d& epipole =
      side == StereoSide::kLeft ? cameras.left_epipole : cameras.right_epipole;
  // The epipolar line through the midpoint joins it to the epipole (which may lie at infinity).
  const Eigen::Vector3d line = epipole.cross(Homogeneous(0.5 * (a_px + b_px)));
  const Eigen::Vector2d epipolar_direction(-line.y(), line.x());
  const Eigen::Vector2d direction = b_px - a_px;
  const double denominator = epipolar_direction.norm() * direction.norm();
  if (!(denominator > 0)) return 0.0;
  const double cosine = std::abs(epipolar_direction.dot(direction)) / denominator;
  return std::acos(std::min(1.0, cosine));
}

EpipolarCoordinates EpipolarCoordinatesOf(const StereoCameras& cameras,
                                          StereoSide side,
                                          const Eigen::Vector2d& undistorted_px) {
  const BaselineFrame frame = BaselineFrameOf(cameras);
  const Eigen::Vector3d ray = RayDirection(cameras, side, undistorted_px);
  const double along = ray.dot(frame.baseline);
  const double forward = ray.dot(frame.forward);
  const double down = ray.dot(frame.down);
  EpipolarCoordinates coordinates;
  coordinates.row = std::atan2(down, forward);
  coordinates.column = std::atan2(std::hypot(forward, down), along);
  return coordinates;
}

std::optional<ClosestPoints> ClosestPointsOfLines(const Eigen::Vector3d& p,
                                                  const Eigen::Vector3d& u,
                                                  const Eigen::Vector3d& q,
                                                  const Eigen::Vector3d& v) {
  const Eigen::Vector3d w = p - q;
  const double a = u.dot(u), b = u.dot(v), c = v.dot(v), d = u.dot(w), e = v.dot(w);
  const double denominator = a * c - b * b;
  if (!(denominator > 1e-12 * a * c)) return std::nullopt;
  ClosestPoints closest;
  closest.s = (b * e - c * d) / denominator;
  closest.t = (a * e - b * d) / denominator;
  closest.gap = ((p + closest.s * u) - (q + closest.t * v)).norm();
  return closest;
}

ImagePrimitives UndistortPrimitives(const StereoCameras& cameras,
                                    StereoSide side,
                                    const ImagePrimitives& primitives) {
  const scenes::PinholeCamera& camera = cameras.Camera(side);
  if (camera.distortion.IsZero()) return primitives;
  ImagePrimitives undistorted = primitives;
  // Every point of the view in one call: segment ends, junctions, then 72 points per ellipse.
  constexpr int kEllipsePoints = 72;
  std::vector<cv::Point2d> pixels;
  for (const LineSegment2d& segment : primitives.lines.segments) {
    pixels.emplace_back(segment.start_px.x(), segment.start_px.y());
    pixels.emplace_back(segment.end_px.x(), segment.end_px.y());
  }
  for (const Junction2d& junction : primitives.lines.junctions) {
    pixels.emplace_back(junction.position_px.x(), junction.position_px.y());
  }
  for (const Ellipse2d& ellipse : primitives.ellipses) {
    const double c = std::cos(ellipse.angle_rad), s = std::sin(ellipse.angle_rad);
    for (int i = 0; i < kEllipsePoints; ++i) {
      const double t = 2.0 * M_PI * i / kEllipsePoints;
      const double x = ellipse.semi_axes_px.x() * std::cos(t);
      const double y = ellipse.semi_axes_px.y() * std::sin(t);
      pixels.emplace_back(ellipse.centre_px.x() + c * x - s * y,
                          ellipse.centre_px.y() + s * x + c * y);
    }
  }
  const std::vector<cv::Point2d> mapped = UndistortPixels(camera, pixels);
  size_t next = 0;
  const auto take = [&] {
    const cv::Point2d& p = mapped[next++];
    return Eigen::Vector2d(p.x, p.y);
  };
  for (LineSegment2d& segment : undistorted.lines.segments) {
    segment.start_px = take();
    segment.end_px = take();
  }
  for (Junction2d& junction : undistorted.lines.junctions) junction.position_px = take();
  std::vector<Ellipse2d> ellipses;
  for (const Ellipse2d& ellipse : primitives.ellipses) {
    std::vector<Eigen::Vector2d> points;
    points.reserve(kEllipsePoints);
    for (int i = 0; i < kEllipsePoints; ++i) points.push_back(take());
    std::optional<Ellipse2d> refitted = FitEllipseAlgebraic(points);
    if (!refitted) {  // distortion this strong makes no ellipse of it: keep it as it was, so
      ellipses.push_back(ellipse);  // indices still name the detector's ellipses
      continue;
    }
    refitted->rms_residual_px = ellipse.rms_residual_px;
    refitted->arc_coverage = ellipse.arc_coverage;
    refitted->chains = ellipse.chains;
    refitted->point_count = ellipse.point_count;
    ellipses.push_back(*refitted);
  }
  undistorted.ellipses = std::move(ellipses);
  return undistorted;
}

std::ostream& operator<<(std::ostream& os, const StereoCameras& cameras) {
  return os << "StereoCameras{baseline " << cameras.Centre(StereoSide::kRight).norm() << " mm, "
            << cameras.rig << "}";
}

std::ostream& operator<<(std::ostream& os, const RegionOfInterest& region) {
  os << "RegionOfInterest{depth [" << region.min_depth_mm << ", " << region.max_depth_mm << "] mm";
  if (region.use_box) {
    os << ", box [" << region.box_min_mm.transpose() << "] – [" << region.box_max_mm.transpose()
       << "] mm";
  }
  return os << "}";
}

std::ostream& operator<<(std::ostream& os, const EpipolarCoordinates& coordinates) {
  return os << "EpipolarCoordinates{row " << coordinates.row << " rad, column "
            << coordinates.column << " rad}";
}

}  // namespace palletlab::recog
