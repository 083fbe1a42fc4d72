#include "scenes/stereo_rig.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>
#include <sstream>
#include <vector>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::scenes {
namespace {

using testing::IsNear;

// A camera at `centre` looking at `target`, image x roughly along world +x.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& centre,
                         const Eigen::Vector3d& target,
                         double roll_rad) {
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x =
      (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z) * z).normalized();
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  world_from_cam.linear() << x, z.cross(x), z;
  world_from_cam.linear() =
      world_from_cam.linear() * Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ());
  world_from_cam.translation() = centre;
  return world_from_cam;
}

// A converging rig with no special alignment (thesis §4.5.7): different intrinsics and lens
// distortion per camera, a slightly vertical baseline and a small roll between the cameras.
StereoRig GeneralRig() {
  StereoRig rig;
  rig.left.intrinsics = {.fx = 1150.0, .fy = 1160.0, .cx = 250.3, .cy = 261.2};
  rig.left.distortion = {.k1 = -0.12, .k2 = 0.05, .p1 = 0.0008, .p2 = -0.0004, .k3 = 0.0};
  rig.right.intrinsics = {.fx = 1120.0, .fy = 1115.0, .cx = 259.1, .cy = 249.8};
  rig.right.distortion = {.k1 = -0.09, .k2 = 0.02, .p1 = -0.0005, .p2 = 0.0007, .k3 = 0.01};
  rig.left.world_from_cam = LookAt({-60.0, -320.0, 560.0}, {3.0, -2.0, 0.0}, 0.01);
  rig.right.world_from_cam = LookAt({60.0, -317.0, 566.0}, {-4.0, 5.0, 0.0}, -0.02);
  return rig;
}

// Random points on and above the pallet region that both cameras see.
std::vector<Eigen::Vector3d> PointsSeenByBoth(const StereoRig& rig, int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> xy(-110.0, 110.0);
  std::uniform_real_distribution<double> height(0.0, 120.0);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < count) {
    const Eigen::Vector3d point(xy(rng), xy(rng), height(rng));
    const auto left = Project(rig.left, point);
    const auto right = Project(rig.right, point);
    if (left && right && IsInImage(rig.left, *left) && IsInImage(rig.right, *right)) {
      points.push_back(point);
    }
  }
  return points;
}

Eigen::Vector2d UndistortedPixel(const PinholeCamera& camera,
                                 const Eigen::Vector3d& point_in_world) {
  return (ProjectionMatrix(camera) * point_in_world.homogeneous()).hnormalized();
}

TEST(RightFromLeft, MapsLeftCameraCoordinatesToRight) {
  const StereoRig rig = GeneralRig();
  std::mt19937 rng(1);
  for (const Eigen::Vector3d& point : PointsSeenByBoth(rig, 20, rng)) {
    EXPECT_THAT(RightFromLeft(rig) * (CamFromWorld(rig.left) * point),
                IsNear(Eigen::Vector3d(CamFromWorld(rig.right) * point), 1e-9));
  }
  EXPECT_NEAR(BaselineMm(rig), (Eigen::Vector3d(120.0, 3.0, 6.0)).norm(), 1e-12);
  EXPECT_NEAR(RightFromLeft(rig).translation().norm(), BaselineMm(rig), 1e-9);
}

TEST(EssentialMatrix, HasTheEpipolarConstraintAndSingularValuesOneOneZero) {
  const StereoRig rig = GeneralRig();
  const Eigen::Matrix3d essential = EssentialMatrix(rig);
  const Eigen::Vector3d singular = Eigen::JacobiSVD<Eigen::Matrix3d>(essential).singularValues();
  EXPECT_THAT(singular, IsNear(Eigen::Vector3d(1, 1, 0), 1e-12));
  std::mt19937 rng(2);
  for (const Eigen::Vector3d& point : PointsSeenByBoth(rig, 50, rng)) {
    const Eigen::Vector3d left = (CamFromWorld(rig.left) * point).normalized();
    const Eigen::Vector3d right = (CamFromWorld(rig.right) * point).normalized();
    EXPECT_NEAR(right.dot(essential * left), 0.0, 1e-12);
  }
}

TEST(FundamentalMatrix, UndistortedProjectionsSatisfyTheEpipolarConstraint) {
  const StereoRig rig = GeneralRig();
  const Eigen::Matrix3d fundamental = FundamentalMatrix(rig);
  EXPECT_NEAR(fundamental.norm(), 1.0, 1e-12);
  std::mt19937 rng(3);
  for (const Eigen::Vector3d& point : PointsSeenByBoth(rig, 200, rng)) {
    const Eigen::Vector3d left = UndistortedPixel(rig.left, point).homogeneous();
    const Eigen::Vector3d right = UndistortedPixel(rig.right, point).homogeneous();
    // Relative residual, and the distance of the right pixel from the left pixel's epipolar line.
    EXPECT_LT(std::abs(right.dot(fundamental * left)) / (left.norm() * right.norm()), 1e-9);
    const Eigen::Vector3d line = fundamental * left;
    EXPECT_LT(std::abs(right.dot(line)) / line.head<2>().norm(), 1e-6);
  }
}

TEST(FundamentalMatrix, AgreesWithOpenCvEightPointOnExactCorrespondences) {
  const StereoRig rig = GeneralRig();
  std::mt19937 rng(4);
  std::vector<cv::Point2d> left, right;
  for (const Eigen::Vector3d& point : PointsSeenByBoth(rig, 60, rng)) {
    const Eigen::Vector2d l = UndistortedPixel(rig.left, point),
                          r = UndistortedPixel(rig.right, point);
    left.emplace_back(l.x(), l.y());
    right.emplace_back(r.x(), r.y());
  }
  const cv::Mat opencv = cv::findFundamentalMat(left, right, cv::FM_8POINT);
  ASSERT_FALSE(opencv.empty());
  Eigen::Matrix3d expected;
  cv::cv2eigen(opencv, expected);
  expected /= expected.norm();
  Eigen::Matrix3d ours = FundamentalMatrix(rig);
  if (ours.cwiseProduct(expected).sum() < 0) ours = -ours;  // F is defined up to sign
  EXPECT_THAT(ours, IsNear(expected, 1e-7));
}

TEST(StereoRectification, RectifiedCorrespondencesShareARow) {
  const StereoRig rig = GeneralRig();
  for (const double alpha : {-1.0, 0.0, 1.0}) {
    const Rectification rectification = StereoRectification(rig, {.alpha = alpha});
    std::mt19937 rng(5);
    for (const Eigen::Vector3d& point : PointsSeenByBoth(rig, 200, rng)) {
      const auto left =
          RectifyPixel(rig.left, rectification.R1, rectification.P1, *Project(rig.left, point));
      const auto right =
          RectifyPixel(rig.right, rectification.R2, rectification.P2, *Project(rig.right, point));
      ASSERT_TRUE(left && right);
      EXPECT_NEAR(left->y(), right->y(), 1e-6)
          << "alpha " << alpha << " point " << point.transpose();
      EXPECT_GT(left->x(), right->x()) << "a point in front of both cameras has positive disparity";
    }
  }
}

TEST(StereoRectification, RotatesBothCamerasToOneOrientationAlongTheBaseline) {
  const StereoRig rig = GeneralRig();
  const Rectification rectification = StereoRectification(rig);
  for (const Eigen::Matrix3d& rotation : {rectification.R1, rectification.R2}) {
    EXPECT_THAT(Eigen::Matrix3d(rotation * rotation.transpose()),
                IsNear(Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_NEAR(rotation.determinant(), 1.0, 1e-12);
  }
  // world_from_rect is the same rotation for both cameras, with its x axis along the baseline.
  const Eigen::Matrix3d world_from_rect_left =
      rig.left.world_from_cam.linear() * rectification.R1.transpose();
  const Eigen::Matrix3d world_from_rect_right =
      rig.right.world_from_cam.linear() * rectification.R2.transpose();
  EXPECT_THAT(world_from_rect_left, IsNear(world_from_rect_right, 1e-9));
  const Eigen::Vector3d baseline_in_world =
      (CentreInWorld(rig.right) - CentreInWorld(rig.left)).normalized();
  EXPECT_THAT(Eigen::Vector3d(world_from_rect_left.col(0)), IsNear(baseline_in_world, 1e-9));
  // P1 = K'[I | 0], P2 = K'[I | −f'B e_x] with a shared K' (zero disparity).
  EXPECT_THAT(rectification.P1.leftCols<3>(),
              IsNear(Eigen::Matrix3d(rectification.P2.leftCols<3>()), 1e-12));
  EXPECT_THAT(rectification.P1.col(3), IsNear(Eigen::Vector3d::Zero(), 1e-12));
  EXPECT_NEAR(rectification.P2(0, 3),
              -rectification.P2(0, 0) * BaselineMm(rig),
              1e-9 * rectification.P2(0, 0) * BaselineMm(rig));
  EXPECT_NEAR(rectification.P2(1, 3), 0.0, 1e-9);
  EXPECT_EQ(rectification.width_px, 512);
  EXPECT_EQ(rectification.height_px, 512);
}

TEST(StereoRectification, QReprojectsDisparityToTheRectifiedLeftFrame) {
  const StereoRig rig = GeneralRig();
  const Rectification rectification = StereoRectification(rig, {.alpha = 0.0});
  std::mt19937 rng(6);
  for (const Eigen::Vector3d& point : PointsSeenByBoth(rig, 100, rng)) {
    const Eigen::Vector2d left =
        *RectifyPixel(rig.left, rectification.R1, rectification.P1, *Project(rig.left, point));
    const Eigen::Vector2d right =
        *RectifyPixel(rig.right, rectification.R2, rectification.P2, *Project(rig.right, point));
    const Eigen::Vector4d homogeneous =
        rectification.Q * Eigen::Vector4d(left.x(), left.y(), left.x() - right.x(), 1.0);
    const Eigen::Vector3d expected = rectification.R1 * (CamFromWorld(rig.left) * point);
    EXPECT_THAT(Eigen::Vector3d(homogeneous.hnormalized()), IsNear(expected, 1e-6));
  }
}

TEST(RectifyPixel, AgreesWithOpenCvUndistortPointsWithRAndP) {
  const StereoRig rig = GeneralRig();
  const Rectification rectification = StereoRectification(rig);
  cv::Mat k, distortion, r2, p2;
  cv::eigen2cv(CameraMatrix(rig.right.intrinsics), k);
  distortion = (cv::Mat_<double>(1, 5) << rig.right.distortion.k1,
                rig.right.distortion.k2,
                rig.right.distortion.p1,
                rig.right.distortion.p2,
                rig.right.distortion.k3);
  cv::eigen2cv(rectification.R2, r2);
  cv::eigen2cv(rectification.P2, p2);
  std::vector<cv::Point2d> pixels, rectified;
  for (double v = 0; v < 512; v += 37) {
    for (double u = 0; u < 512; u += 41) pixels.emplace_back(u, v);
  }
  cv::undistortPoints(
      pixels,
      rectified,
      k,
      distortion,
      r2,
      p2,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 2000, 1e-13));
  for (size_t i = 0; i < pixels.size(); ++i) {
    const auto ours =
        RectifyPixel(rig.right, rectification.R2, rectification.P2, {pixels[i].x, pixels[i].y});
    ASSERT_TRUE(ours.has_value());
    EXPECT_THAT(*ours, IsNear(Eigen::Vector2d(rectified[i].x, rectified[i].y), 1e-6)) << pixels[i];
    // And back.
    const auto back = UnrectifyPixel(rig.right, rectification.R2, rectification.P2, *ours);
    ASSERT_TRUE(back.has_value());
    EXPECT_THAT(*back, IsNear(Eigen::Vector2d(pixels[i].x, pixels[i].y), 1e-9));
  }
}

TEST(StereoRectification, RejectsDifferentImageSizesAndBadAlpha) {
  StereoRig rig = GeneralRig();
  EXPECT_THROW(StereoRectification(rig, {.alpha = 2.0}), std::invalid_argument);
  rig.right.width_px = 640;
  EXPECT_THROW(StereoRectification(rig), std::invalid_argument);
  rig = GeneralRig();
  rig.right.world_from_cam.translation() = rig.left.world_from_cam.translation();
  EXPECT_THROW(rig.Check(), std::invalid_argument);
}

TEST(Triangulate, RecoversExactPointsFromDistortedPixels) {
  const StereoRig rig = GeneralRig();
  std::mt19937 rng(7);
  for (const Eigen::Vector3d& point : PointsSeenByBoth(rig, 200, rng)) {
    const auto result = Triangulate(rig, *Project(rig.left, point), *Project(rig.right, point));
    ASSERT_TRUE(result.has_value());
    EXPECT_THAT(result->point_in_world, IsNear(point, 1e-6));
    EXPECT_LT(result->ray_gap_mm, 1e-6);
  }
}

TEST(Triangulate, OffEpipolarPixelsGiveARayGap) {
  const StereoRig rig = GeneralRig();
  const Eigen::Vector3d point(10.0, -20.0, 30.0);
  const auto result = Triangulate(
      rig, *Project(rig.left, point), *Project(rig.right, point) + Eigen::Vector2d(0, 2));
  ASSERT_TRUE(result.has_value());
  // Two pixels at ~1100 px focal length and ~620 mm: about 1 mm between the rays.
  EXPECT_GT(result->ray_gap_mm, 0.5);
  EXPECT_LT(result->ray_gap_mm, 2.0);
  EXPECT_LT((result->point_in_world - point).norm(), 2.0);
}

TEST(Triangulate, RaysMeetingBehindTheCamerasGiveNothing) {
  StereoRig rig = GeneralRig();
  // Cameras looking apart: the left's pixel at its right edge, the right's at its left edge of
  // a diverging pair cross behind them.
  rig.left.world_from_cam = LookAt({-60, 0, 600}, {-400, 0, 0}, 0.0);
  rig.right.world_from_cam = LookAt({60, 0, 600}, {400, 0, 0}, 0.0);
  EXPECT_FALSE(Triangulate(rig, {255.5, 255.5}, {255.5, 255.5}).has_value());
}

TEST(StereoRig, PrintsBothCameras) {
  std::ostringstream os;
  os << GeneralRig() << " " << StereoRectification(GeneralRig());
  EXPECT_THAT(os.str(), ::testing::HasSubstr("left="));
  EXPECT_THAT(os.str(), ::testing::HasSubstr("right="));
  EXPECT_THAT(os.str(), ::testing::HasSubstr("Q="));
}

}  // namespace
}  // namespace palletlab::scenes
