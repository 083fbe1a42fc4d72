#include "scenes/default_rig.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::scenes {
namespace {

using testing::IsNear;

std::vector<Eigen::Vector3d> RegionCorners(double region_mm) {
  const double half = 0.5 * region_mm;
  return {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
}

// Smallest distance of a pixel from the image border (edges at −0.5 and W − 0.5), pixels.
double DistanceInsideImage(const PinholeCamera& camera, const Eigen::Vector2d& pixel) {
  return std::min({pixel.x() + 0.5,
                   camera.width_px - 0.5 - pixel.x(),
                   pixel.y() + 0.5,
                   camera.height_px - 0.5 - pixel.y()});
}

TEST(DefaultRig, PalletCentreProjectsToTheImageCentreOfBothCameras) {
  const StereoRig rig = DefaultRig();
  for (const PinholeCamera* camera : {&rig.left, &rig.right}) {
    const auto pixel = Project(*camera, Eigen::Vector3d::Zero());
    ASSERT_TRUE(pixel.has_value());
    EXPECT_THAT(*pixel, IsNear(Eigen::Vector2d(255.5, 255.5), 1e-9));
  }
}

TEST(DefaultRig, RegionCornersLieInsideBothImagesAndTheTightestTouchesTheMargin) {
  const DefaultRigOptions options;
  const StereoRig rig = DefaultRig(options);
  double tightest_px = std::numeric_limits<double>::infinity();
  for (const PinholeCamera* camera : {&rig.left, &rig.right}) {
    for (const Eigen::Vector3d& corner : RegionCorners(options.region_mm)) {
      const auto pixel = Project(*camera, corner);
      ASSERT_TRUE(pixel.has_value());
      EXPECT_TRUE(IsInImage(*camera, *pixel)) << corner.transpose() << " -> " << pixel->transpose();
      tightest_px = std::min(tightest_px, DistanceInsideImage(*camera, *pixel));
    }
  }
  // The focal length is the largest that fits: the region fills the view up to the margin.
  EXPECT_NEAR(tightest_px, options.margin_px, 1e-9);
}

TEST(DefaultRig, HasTheThesisBaselineAndDistances) {
  const StereoRig rig = DefaultRig();
  EXPECT_NEAR(BaselineMm(rig), 120.0, 1e-9);
  EXPECT_NEAR(CentreInWorld(rig.left).norm(), 650.0, 1e-9);
  EXPECT_NEAR(CentreInWorld(rig.right).norm(), 650.0, 1e-9);
  EXPECT_NEAR(RightFromLeft(rig).translation().norm(), 120.0, 1e-9);
  // Left is left: the left camera sees the right camera's centre to its right (x > 0).
  EXPECT_GT((CamFromWorld(rig.left) * CentreInWorld(rig.right)).x(), 0.0);
}

TEST(DefaultRig, OpticalAxesConvergeOnThePalletCentre) {
  const StereoRig rig = DefaultRig();
  for (const PinholeCamera* camera : {&rig.left, &rig.right}) {
    const Eigen::Vector3d axis = camera->world_from_cam.linear().col(2);
    const Eigen::Vector3d centre = CentreInWorld(*camera);
    // Distance from the world origin to the line centre + s · axis, and it lies in front.
    EXPECT_LT(centre.cross(axis).norm(), 1e-9);
    EXPECT_GT(-centre.dot(axis), 0.0);
  }
}

TEST(DefaultRig, LooksDownAtTheTiltAndImageRowsFollowTheBaseline) {
  for (const double tilt_deg : {0.0, 30.0, 45.0}) {
    const StereoRig rig = DefaultRig({.tilt_deg = tilt_deg});
    // The midpoint of the baseline lies on the line of sight tilted by tilt_deg from the vertical.
    const Eigen::Vector3d midpoint = 0.5 * (CentreInWorld(rig.left) + CentreInWorld(rig.right));
    const double tilt_measured_deg =
        std::atan2(-midpoint.y(), midpoint.z()) * 180.0 / std::numbers::pi;
    EXPECT_NEAR(tilt_measured_deg, tilt_deg, 1e-9);
    EXPECT_NEAR(midpoint.x(), 0.0, 1e-12);
    for (const PinholeCamera* camera : {&rig.left, &rig.right}) {
      const Eigen::Matrix3d rotation = camera->world_from_cam.linear();
      EXPECT_GT(rotation.col(0).x(), 0.99) << "image x along world +x, tilt " << tilt_deg;
      EXPECT_LT(rotation.col(2).z(), 0.0) << "looking down";
      // Image down points away from the pallet's far (+y) side.
      EXPECT_LE(rotation.col(1).y(), 1e-12);
    }
  }
}

TEST(DefaultRig, FocalLengthAndResolutionAreTheDocumentedFigures) {
  // The figures quoted in default_rig.h; this test keeps them honest.
  const StereoRig rig = DefaultRig();
  for (const PinholeCamera* camera : {&rig.left, &rig.right}) {
    EXPECT_EQ(camera->width_px, 512);
    EXPECT_EQ(camera->height_px, 512);
    EXPECT_EQ(camera->intrinsics.fx, camera->intrinsics.fy);
    EXPECT_TRUE(camera->distortion.IsZero());
    EXPECT_NEAR(camera->intrinsics.fx, 1141.2, 0.05);
    EXPECT_NEAR(650.0 / camera->intrinsics.fx, 0.570, 0.0005);
    EXPECT_NEAR(650.0 / camera->intrinsics.fx / std::cos(std::numbers::pi / 6), 0.658, 0.0005);
  }
  EXPECT_EQ(rig.left.intrinsics.fx, rig.right.intrinsics.fx);
  const Eigen::Vector3d left_axis = rig.left.world_from_cam.linear().col(2);
  const Eigen::Vector3d right_axis = rig.right.world_from_cam.linear().col(2);
  EXPECT_NEAR(std::acos(left_axis.dot(right_axis)), 2 * std::asin(60.0 / 650.0), 1e-9);
  EXPECT_NEAR(2 * std::asin(60.0 / 650.0) * 180 / std::numbers::pi, 10.6, 0.05);
}

TEST(DefaultRig, SmallerRegionGivesLongerFocalLength) {
  const double region_250 = DefaultRig().left.intrinsics.fx;
  const double region_150 = DefaultRig({.region_mm = 150.0}).left.intrinsics.fx;
  EXPECT_GT(region_150, 1.5 * region_250);
}

TEST(DefaultRigOptions, CheckRejectsBrokenFields) {
  EXPECT_NO_THROW(DefaultRigOptions{}.Check());
  EXPECT_THROW(DefaultRig({.distance_mm = 0.0}), std::invalid_argument);
  EXPECT_THROW(DefaultRig({.distance_mm = 50.0, .baseline_mm = 120.0}), std::invalid_argument);
  EXPECT_THROW(DefaultRig({.tilt_deg = 85.0}), std::invalid_argument);
  EXPECT_THROW(DefaultRig({.width_px = 0}), std::invalid_argument);
  EXPECT_THROW(DefaultRig({.margin_px = 300.0}), std::invalid_argument);
  // A region so large that its far corners lie behind the cameras.
  EXPECT_THROW(DefaultRig({.tilt_deg = 80.0, .region_mm = 5000.0}), std::invalid_argument);
  std::ostringstream os;
  os << DefaultRigOptions{};
  EXPECT_THAT(os.str(), ::testing::HasSubstr("tilt_deg=30"));
}

}  // namespace
}  // namespace palletlab::scenes
