// The shared stereo geometry: camera matrices in the left frame, epipolar coordinates, back-
// projected planes, undistortion of primitives.
#include "recog/stereo_geometry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/recog/stereo_test_scene.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::recog {
namespace {

using palletlab::testing::IsNear;
using testing::DefaultCameras;
using testing::LeftFromWorld;
using testing::ProjectExact;

TEST(StereoCameras, LeftCameraIsTheWorld) {
  const scenes::StereoRig rig = scenes::DefaultRig();
  const StereoCameras cameras = StereoCamerasFromRig(rig);
  Eigen::Matrix<double, 3, 4> k_identity = Eigen::Matrix<double, 3, 4>::Zero();
  k_identity.leftCols<3>() = scenes::CameraMatrix(rig.left.intrinsics);
  EXPECT_THAT(cameras.left_projection, IsNear(k_identity, 1e-9));
  // A world point projects to the same pixel through the rig and through the left-frame matrices.
  const Eigen::Vector3d in_world(20, -30, 15);
  const Eigen::Vector3d in_left = LeftFromWorld() * in_world;
  EXPECT_THAT(ProjectExact(cameras, StereoSide::kRight, in_left),
              IsNear(scenes::Project(rig.right, in_world).value(), 1e-9));
  EXPECT_NEAR(cameras.Centre(StereoSide::kRight).norm(), 120.0, 1e-9);
}

TEST(EpipolarCoordinates, CorrespondingPointsShareTheRow) {
  const StereoCameras cameras = DefaultCameras();
  for (const Eigen::Vector3d& in_world :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(-100, 80, 30), Eigen::Vector3d(90, -110, 60)}) {
    const Eigen::Vector3d p = LeftFromWorld() * in_world;
    const EpipolarCoordinates l = EpipolarCoordinatesOf(
        cameras, StereoSide::kLeft, ProjectExact(cameras, StereoSide::kLeft, p));
    const EpipolarCoordinates r = EpipolarCoordinatesOf(
        cameras, StereoSide::kRight, ProjectExact(cameras, StereoSide::kRight, p));
    EXPECT_NEAR(l.row, r.row, 1e-12) << l << " " << r;
    // The right camera, farther along the baseline, sees the point farther from its direction.
    EXPECT_GT(l.column, 0.0);
    EXPECT_GT(r.column, l.column);
  }
}

TEST(EpipolarAngle, LineAlongTheBaselineIsEpipolar) {
  const StereoCameras cameras = DefaultCameras();
  const Eigen::Vector3d a = LeftFromWorld() * Eigen::Vector3d(10, 10, 10);
  const Eigen::Vector3d along = a + 50 * cameras.Centre(StereoSide::kRight).normalized();
  const Eigen::Vector3d across = a + 50 * Eigen::Vector3d::UnitY();
  for (const StereoSide side : {StereoSide::kLeft, StereoSide::kRight}) {
    EXPECT_LT(
        EpipolarAngleRad(
            cameras, side, ProjectExact(cameras, side, a), ProjectExact(cameras, side, along)),
        1e-7);  // acos near 1 resolves about 1e-8 rad
    EXPECT_GT(
        EpipolarAngleRad(
            cameras, side, ProjectExact(cameras, side, a), ProjectExact(cameras, side, across)),
        1.4);
  }
}

TEST(BackProjectedPlane, ContainsTheSegment) {
  const StereoCameras cameras = DefaultCameras();
  const Eigen::Vector3d a = LeftFromWorld() * Eigen::Vector3d(-40, 20, 5);
  const Eigen::Vector3d b = LeftFromWorld() * Eigen::Vector3d(30, 50, 45);
  for (const StereoSide side : {StereoSide::kLeft, StereoSide::kRight}) {
    const Eigen::Vector4d plane = BackProjectedPlane(
        cameras, side, ProjectExact(cameras, side, a), ProjectExact(cameras, side, b));
    EXPECT_NEAR(plane.dot(a.homogeneous()), 0.0, 1e-9);
    EXPECT_NEAR(plane.dot(b.homogeneous()), 0.0, 1e-9);
    EXPECT_NEAR(plane.dot(cameras.Centre(side).homogeneous()), 0.0, 1e-9);
  }
}

TEST(UndistortPrimitives, MapsDistortedEndPointsToTheUndistortedProjection) {
  scenes::StereoRig rig = scenes::DefaultRig();
  rig.left.distortion = {.k1 = -0.2, .k2 = 0.05, .p1 = 0.001, .p2 = -0.0005, .k3 = 0.0};
  const StereoCameras cameras = StereoCamerasFromRig(rig);
  const Eigen::Vector3d a = LeftFromWorld() * Eigen::Vector3d(-90, 80, 5);
  const Eigen::Vector3d b = LeftFromWorld() * Eigen::Vector3d(100, -60, 20);
  ImagePrimitives distorted;
  LineSegment2d segment;
  segment.start_px = scenes::ProjectInCam(cameras.rig.left, a).value();
  segment.end_px = scenes::ProjectInCam(cameras.rig.left, b).value();
  distorted.lines.segments.push_back(segment);
  const ImagePrimitives undistorted = UndistortPrimitives(cameras, StereoSide::kLeft, distorted);
  ASSERT_EQ(undistorted.lines.segments.size(), 1u);
  EXPECT_GT((segment.start_px - ProjectExact(cameras, StereoSide::kLeft, a)).norm(), 1.0);
  EXPECT_THAT(undistorted.lines.segments[0].start_px,
              IsNear(ProjectExact(cameras, StereoSide::kLeft, a), 1e-6));
  EXPECT_THAT(undistorted.lines.segments[0].end_px,
              IsNear(ProjectExact(cameras, StereoSide::kLeft, b), 1e-6));
  // No distortion: unchanged.
  const ImagePrimitives same = UndistortPrimitives(cameras, StereoSide::kRight, distorted);
  EXPECT_THAT(same.lines.segments[0].start_px, IsNear(segment.start_px, 0.0));
}

TEST(ClosestPointsOfLines, SkewAndParallelLines) {
  const auto closest = ClosestPointsOfLines(Eigen::Vector3d(0, 0, 0),
                                            Eigen::Vector3d(1, 0, 0),
                                            Eigen::Vector3d(0, 1, 2),
                                            Eigen::Vector3d(0, 0, 1));
  ASSERT_TRUE(closest.has_value());
  EXPECT_NEAR(closest->s, 0.0, 1e-12);
  EXPECT_NEAR(closest->t, -2.0, 1e-12);
  EXPECT_NEAR(closest->gap, 1.0, 1e-12);
  EXPECT_FALSE(ClosestPointsOfLines(Eigen::Vector3d::Zero(),
                                    Eigen::Vector3d::UnitX(),
                                    Eigen::Vector3d::UnitY(),
                                    Eigen::Vector3d::UnitX())
                   .has_value());
}

}  // namespace
}  // namespace palletlab::recog
