#include "scenes/pinhole_camera.h"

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

Eigen::Isometry3d RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                      .normalized()
                      .toRotationMatrix();
  pose.translation() = 300.0 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  return pose;
}

// A camera with strong barrel distortion, unequal focal lengths and an off-centre principal
// point; Distort stays one to one out to r = 1 (derivative of the radial map ≥ 0.5).
PinholeCamera StronglyDistortingCamera(std::mt19937& rng) {
  PinholeCamera camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.intrinsics = {.fx = 800.0, .fy = 820.0, .cx = 318.3, .cy = 243.9};
  camera.distortion = {.k1 = -0.35, .k2 = 0.18, .p1 = 0.002, .p2 = -0.0015, .k3 = -0.05};
  camera.world_from_cam = RandomPose(rng);
  return camera;
}

// A world point whose undistorted normalised coordinates lie in [−range, range]², at 200–2000 mm.
Eigen::Vector3d RandomPointInView(const PinholeCamera& camera, double range, std::mt19937& rng) {
  std::uniform_real_distribution<double> normalised(-range, range);
  std::uniform_real_distribution<double> depth(200.0, 2000.0);
  const double z = depth(rng);
  return camera.world_from_cam * Eigen::Vector3d(normalised(rng) * z, normalised(rng) * z, z);
}

cv::Mat CvCameraMatrix(const PinholeCamera& camera) {
  cv::Mat k;
  cv::eigen2cv(CameraMatrix(camera.intrinsics), k);
  return k;
}

cv::Mat CvDistortion(const Distortion& d) {
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

TEST(Project, AgreesWithOpenCvProjectPointsUnderStrongDistortion) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const PinholeCamera camera = StronglyDistortingCamera(rng);
    std::vector<cv::Point3d> object_points;
    std::vector<Eigen::Vector3d> points_in_world;
    for (int i = 0; i < 200; ++i) {
      points_in_world.push_back(RandomPointInView(camera, 0.7, rng));
      object_points.emplace_back(
          points_in_world.back().x(), points_in_world.back().y(), points_in_world.back().z());
    }
    const Eigen::Isometry3d cam_from_world = CamFromWorld(camera);
    cv::Mat rotation, rvec, tvec;
    cv::eigen2cv(Eigen::Matrix3d(cam_from_world.linear()), rotation);
    cv::Rodrigues(rotation, rvec);
    cv::eigen2cv(Eigen::Vector3d(cam_from_world.translation()), tvec);
    std::vector<cv::Point2d> image_points;
    cv::projectPoints(object_points,
                      rvec,
                      tvec,
                      CvCameraMatrix(camera),
                      CvDistortion(camera.distortion),
                      image_points);
    for (size_t i = 0; i < points_in_world.size(); ++i) {
      const std::optional<Eigen::Vector2d> pixel = Project(camera, points_in_world[i]);
      ASSERT_TRUE(pixel.has_value());
      EXPECT_THAT(*pixel, IsNear(Eigen::Vector2d(image_points[i].x, image_points[i].y), 1e-6))
          << "point " << i << " of " << camera;
    }
  }
}

TEST(Project, PointsOnOrBehindTheCameraPlaneGiveNothing) {
  PinholeCamera camera;
  EXPECT_FALSE(ProjectInCam(camera, Eigen::Vector3d(10, 10, -5)).has_value());
  EXPECT_FALSE(ProjectInCam(camera, Eigen::Vector3d(10, 10, 0)).has_value());
  camera.world_from_cam.translation() = Eigen::Vector3d(0, 0, 100);
  EXPECT_FALSE(Project(camera, Eigen::Vector3d(0, 0, 50)).has_value());
  ASSERT_TRUE(Project(camera, Eigen::Vector3d(0, 0, 150)).has_value());
  EXPECT_THAT(*Project(camera, Eigen::Vector3d(0, 0, 150)),
              IsNear(Eigen::Vector2d(255.5, 255.5), 1e-12));
}

TEST(DistortJacobian, AgreesWithCentralDifferences) {
  const Distortion distortion{.k1 = -0.35, .k2 = 0.18, .p1 = 0.002, .p2 = -0.0015, .k3 = -0.05};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coordinate(-0.8, 0.8);
  const double h = 1e-6;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d point(coordinate(rng), coordinate(rng));
    Eigen::Matrix2d numeric;
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::Vector2d step = h * Eigen::Vector2d::Unit(axis);
      numeric.col(axis) =
          (Distort(distortion, point + step) - Distort(distortion, point - step)) / (2 * h);
    }
    EXPECT_THAT(DistortJacobian(distortion, point), IsNear(numeric, 1e-8))
        << "at " << point.transpose();
  }
}

TEST(Undistort, AgreesWithOpenCvUndistortPointsRunToConvergence) {
  // OpenCV's fixed-point iteration converges for moderate distortion; run it with many iterations
  // and a tight reprojection criterion so it is accurate enough to be a reference.
  PinholeCamera camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.intrinsics = {.fx = 800.0, .fy = 820.0, .cx = 318.3, .cy = 243.9};
  camera.distortion = {.k1 = -0.2, .k2 = 0.05, .p1 = 0.001, .p2 = -0.0012, .k3 = 0.01};
  std::vector<cv::Point2d> distorted;
  for (double v = -0.5; v <= camera.height_px - 0.5; v += 23.9) {
    for (double u = -0.5; u <= camera.width_px - 0.5; u += 31.7) distorted.emplace_back(u, v);
  }
  std::vector<cv::Point2d> undistorted;
  cv::undistortPoints(
      distorted,
      undistorted,
      CvCameraMatrix(camera),
      CvDistortion(camera.distortion),
      cv::noArray(),
      CvCameraMatrix(camera),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 2000, 1e-13));
  const Eigen::Matrix3d k = CameraMatrix(camera.intrinsics);
  for (size_t i = 0; i < distorted.size(); ++i) {
    const std::optional<Eigen::Vector2d> normalised =
        Undistort(camera, Eigen::Vector2d(distorted[i].x, distorted[i].y));
    ASSERT_TRUE(normalised.has_value()) << "pixel " << distorted[i];
    const Eigen::Vector2d pixel = (k * normalised->homogeneous()).hnormalized();
    EXPECT_THAT(pixel, IsNear(Eigen::Vector2d(undistorted[i].x, undistorted[i].y), 1e-6))
        << "pixel " << distorted[i];
  }
}

TEST(Undistort, IsAtLeastAsAccurateAsOpenCvDefault) {
  // Accuracy as the reprojection error |PixelFromNormalised(Undistort(u)) − u| in pixels.
  PinholeCamera camera;
  camera.intrinsics = {.fx = 700.0, .fy = 700.0, .cx = 255.5, .cy = 255.5};
  camera.distortion = {.k1 = -0.25, .k2 = 0.08, .p1 = 0.001, .p2 = 0.0005, .k3 = 0.0};
  std::vector<cv::Point2d> distorted;
  for (double v = -0.5; v <= 511.5; v += 32) {
    for (double u = -0.5; u <= 511.5; u += 32) distorted.emplace_back(u, v);
  }
  std::vector<cv::Point2d> opencv_normalised;
  cv::undistortPoints(
      distorted, opencv_normalised, CvCameraMatrix(camera), CvDistortion(camera.distortion));
  double worst_ours_px = 0, worst_opencv_px = 0;
  for (size_t i = 0; i < distorted.size(); ++i) {
    const Eigen::Vector2d pixel(distorted[i].x, distorted[i].y);
    const std::optional<Eigen::Vector2d> ours = Undistort(camera, pixel);
    ASSERT_TRUE(ours.has_value());
    const double ours_px = (PixelFromNormalised(camera, *ours) - pixel).norm();
    const double opencv_px =
        (PixelFromNormalised(camera, {opencv_normalised[i].x, opencv_normalised[i].y}) - pixel)
            .norm();
    EXPECT_LE(ours_px, opencv_px + 1e-10) << "pixel " << pixel.transpose();
    worst_ours_px = std::max(worst_ours_px, ours_px);
    worst_opencv_px = std::max(worst_opencv_px, opencv_px);
  }
  EXPECT_LT(worst_ours_px, 1e-9) << "OpenCV's 5 iterations reach " << worst_opencv_px << " px";
}

TEST(Undistort, InvertsDistortUnderStrongDistortion) {
  std::mt19937 rng(5);
  const PinholeCamera camera = StronglyDistortingCamera(rng);
  std::uniform_real_distribution<double> coordinate(-0.7, 0.7);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d normalised(coordinate(rng), coordinate(rng));
    const Eigen::Vector2d pixel = PixelFromNormalised(camera, normalised);
    const std::optional<Eigen::Vector2d> recovered = Undistort(camera, pixel);
    ASSERT_TRUE(recovered.has_value()) << "normalised " << normalised.transpose();
    // Distort ∘ Undistort to 1e-9 px, and Undistort ∘ Distort to 1e-9 px of undistorted image.
    EXPECT_THAT(PixelFromNormalised(camera, *recovered), IsNear(pixel, 1e-9));
    EXPECT_THAT(Eigen::Vector2d(recovered->x() * camera.intrinsics.fx,
                                recovered->y() * camera.intrinsics.fy),
                IsNear(Eigen::Vector2d(normalised.x() * camera.intrinsics.fx,
                                       normalised.y() * camera.intrinsics.fy),
                       1e-9));
  }
}

TEST(UndistortNormalised, BeyondTheFoldGivesNothing) {
  // Pure barrel k1 = −0.5: the radial map r (1 − r²/2) peaks at r = √(2/3), radius 0.544.
  const Distortion distortion{.k1 = -0.5};
  EXPECT_FALSE(UndistortNormalised(distortion, Eigen::Vector2d(0.6, 0.0)).has_value());
  EXPECT_FALSE(UndistortNormalised(distortion, Eigen::Vector2d(0.4, 0.4)).has_value());
  const std::optional<Eigen::Vector2d> inside =
      UndistortNormalised(distortion, Eigen::Vector2d(0.5, 0.0));
  ASSERT_TRUE(inside.has_value());
  EXPECT_LT(inside->x(), std::sqrt(2.0 / 3.0));
  EXPECT_THAT(Distort(distortion, *inside), IsNear(Eigen::Vector2d(0.5, 0.0), 1e-14));
}

TEST(BackProjectRay, ContainsTheProjectedPoint) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 5; ++trial) {
    const PinholeCamera camera = StronglyDistortingCamera(rng);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d point_in_world = RandomPointInView(camera, 0.7, rng);
      const std::optional<Eigen::Vector2d> pixel = Project(camera, point_in_world);
      ASSERT_TRUE(pixel.has_value());
      const std::optional<ViewingRay> ray = BackProjectRay(camera, *pixel);
      ASSERT_TRUE(ray.has_value());
      EXPECT_THAT(ray->origin_in_world, IsNear(CentreInWorld(camera), 1e-12));
      EXPECT_NEAR(ray->direction_in_world.norm(), 1.0, 1e-12);
      const Eigen::Vector3d offset = point_in_world - ray->origin_in_world;
      EXPECT_GT(offset.dot(ray->direction_in_world), 0.0);
      EXPECT_LT(offset.cross(ray->direction_in_world).norm(), 1e-9 * offset.norm())
          << "point " << point_in_world.transpose() << " ray " << *ray;
      // Any point of the ray projects to the same pixel.
      const std::optional<Eigen::Vector2d> again =
          Project(camera, ray->origin_in_world + 50.0 * ray->direction_in_world);
      ASSERT_TRUE(again.has_value());
      EXPECT_THAT(*again, IsNear(*pixel, 1e-9));
    }
  }
}

TEST(ProjectionMatrix, AgreesWithProjectWithoutDistortion) {
  std::mt19937 rng(23);
  PinholeCamera camera = StronglyDistortingCamera(rng);
  camera.distortion = {};
  const Eigen::Matrix<double, 3, 4> projection = ProjectionMatrix(camera);
  EXPECT_THAT(
      projection.leftCols<3>(),
      IsNear(Eigen::Matrix3d(CameraMatrix(camera.intrinsics) * CamFromWorld(camera).linear()),
             1e-12));
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d point_in_world = RandomPointInView(camera, 0.8, rng);
    const std::optional<Eigen::Vector2d> pixel = Project(camera, point_in_world);
    ASSERT_TRUE(pixel.has_value());
    EXPECT_THAT((projection * point_in_world.homogeneous()).hnormalized(), IsNear(*pixel, 1e-9));
  }
  // The camera centre is the right null vector of P.
  EXPECT_LT((projection * CentreInWorld(camera).homogeneous()).norm(),
            1e-9 * projection.norm() * 300);
}

TEST(IsInImage, EdgesLieHalfAPixelOutsideTheOuterPixelCentres) {
  PinholeCamera camera;
  camera.width_px = 640;
  camera.height_px = 480;
  EXPECT_TRUE(IsInImage(camera, {-0.5, -0.5}));
  EXPECT_TRUE(IsInImage(camera, {639.5, 479.5}));
  EXPECT_FALSE(IsInImage(camera, {-0.51, 10}));
  EXPECT_FALSE(IsInImage(camera, {10, 479.51}));
}

TEST(PinholeCamera, CheckRejectsBrokenFields) {
  PinholeCamera camera;
  EXPECT_NO_THROW(camera.Check());
  PinholeCamera bad = camera;
  bad.intrinsics.fx = 0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  bad = camera;
  bad.width_px = 0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  // A typo's 40000 px is refused by name, not left to fail allocating the images.
  bad = camera;
  bad.height_px = 40000;
  EXPECT_THAT([&] { bad.Check(); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("PinholeCamera.height_px must lie in [1, 16384]")));
  bad.height_px = 16384;
  bad.width_px = 16384;
  EXPECT_NO_THROW(bad.Check());
  bad = camera;
  bad.distortion.k2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  bad = camera;
  bad.world_from_cam.linear() = Eigen::Vector3d(1, 1, 1).asDiagonal();
  bad.world_from_cam.linear()(0, 0) = 1.01;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  bad = camera;
  bad.world_from_cam.linear() = Eigen::Vector3d(1, 1, -1).asDiagonal();  // a reflection
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  EXPECT_THROW(UndistortOptions{.max_iterations = 0}.Check(), std::invalid_argument);
}

TEST(PinholeCamera, PrintsItsFields) {
  PinholeCamera camera;
  camera.distortion.k1 = -0.25;
  std::ostringstream os;
  os << camera;
  EXPECT_THAT(os.str(), ::testing::HasSubstr("fx=1000"));
  EXPECT_THAT(os.str(), ::testing::HasSubstr("k1=-0.25"));
  EXPECT_THAT(os.str(), ::testing::HasSubstr("512x512"));
}

}  // namespace
}  // namespace palletlab::scenes
