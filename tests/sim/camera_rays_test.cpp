#include "sim/camera_rays.h"

#include <gtest/gtest.h>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::sim {
namespace {

using testing::IsNear;

scenes::PinholeCamera DistortedCamera() {
  scenes::PinholeCamera camera;
  camera.width_px = 512;
  camera.height_px = 384;
  camera.intrinsics = {1141.2, 1139.0, 258.3, 190.1};
  camera.distortion = {-0.25, 0.12, 1e-3, -5e-4, -0.02};
  camera.world_from_cam.translation() << 10, -300, 600;
  camera.world_from_cam.linear() =
      Eigen::AngleAxisd(2.6, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  return camera;
}

TEST(CameraRays, PixelCentreRaysMatchBackProjectRay) {
  const scenes::PinholeCamera camera = DistortedCamera();
  const CameraRays rays(camera);
  for (int y = 0; y < camera.height_px; y += 7) {
    for (int x = 0; x < camera.width_px; x += 5) {
      const Eigen::Vector2d pixel(x, y);
      const auto expected = scenes::BackProjectRay(camera, pixel);
      const auto ray = rays.RayThrough(pixel);
      ASSERT_TRUE(expected.has_value());
      ASSERT_TRUE(ray.has_value());
      EXPECT_THAT(ray->origin_mm, IsNear(expected->origin_in_world, 1e-9));
      EXPECT_THAT(ray->direction, IsNear(expected->direction_in_world, 1e-6))
          << "pixel " << x << ", " << y;
    }
  }
}

TEST(CameraRays, UndistortionTableIsAccurateToAThousandthOfAPixel) {
  const CameraRays rays(DistortedCamera());
  const double error_px = MaxUndistortionTableError(rays, 300);
  EXPECT_LT(error_px, 1e-3);
  EXPECT_GT(error_px, 0.0);  // off the nodes the table does interpolate
}

TEST(CameraRays, WithoutDistortionRaysAreExactEverywhere) {
  scenes::PinholeCamera camera = DistortedCamera();
  camera.distortion = {};
  const CameraRays rays(camera);
  EXPECT_LT(MaxUndistortionTableError(rays, 100), 1e-9);
  const Eigen::Vector2d pixel(100.37, 20.81);
  EXPECT_THAT(rays.RayThrough(pixel)->direction,
              IsNear(scenes::BackProjectRay(camera, pixel)->direction_in_world, 1e-12));
}

TEST(CameraRays, SamplesOutsideThePixelAreaHaveNoRay) {
  const CameraRays rays(DistortedCamera());
  EXPECT_TRUE(rays.RayThrough(Eigen::Vector2d(-0.5, -0.5)).has_value());
  EXPECT_FALSE(rays.RayThrough(Eigen::Vector2d(-0.51, 3)).has_value());
  EXPECT_FALSE(rays.RayThrough(Eigen::Vector2d(3, 383.6)).has_value());
}

TEST(CameraRayOptions, CheckRejectsStepsThatMissPixelCentres) {
  EXPECT_THROW(CameraRayOptions{.table_step_px = 0.3}.Check(), std::invalid_argument);
  EXPECT_THROW(CameraRayOptions{.table_step_px = 2.0}.Check(), std::invalid_argument);
  EXPECT_NO_THROW(CameraRayOptions{.table_step_px = 0.25}.Check());
}

}  // namespace
}  // namespace palletlab::sim
