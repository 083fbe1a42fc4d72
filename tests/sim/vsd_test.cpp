// VSD on hand-made distance maps (BOP 2019 visibility, τ relative to the diameter) and the
// ray-cast distance map of a box against its analytic distance.
#include "sim/vsd.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scenes/image_png.h"

namespace palletlab::sim {
namespace {

using ::testing::DoubleNear;
using ::testing::ElementsAre;

DistanceMap Filled(int width, int height, float value) {
  return {width, height, std::vector<float>(static_cast<size_t>(width) * height, value)};
}

TEST(VsdErrors, IdenticalShiftedMissingAndOccluded) {
  const VsdOptions options{.delta_mm = 15.0, .taus = {0.05, 0.15}};
  const double diameter_mm = 100.0;  // τ = 5 mm and 15 mm
  const DistanceMap test = Filled(4, 1, 600.0f);
  const DistanceMap truth = Filled(4, 1, 600.0f);
  EXPECT_THAT(VsdErrors(options, test, truth, truth, diameter_mm),
              ElementsAre(DoubleNear(0.0, 1e-12), DoubleNear(0.0, 1e-12)));
  // 10 mm behind the truth (and the scene, within δ): fails τ = 5 mm, passes τ = 15 mm.
  const DistanceMap behind = Filled(4, 1, 610.0f);
  EXPECT_THAT(VsdErrors(options, test, behind, truth, diameter_mm),
              ElementsAre(DoubleNear(1.0, 1e-12), DoubleNear(0.0, 1e-12)));
  // Rendered nowhere: every visible truth pixel is a discrepancy.
  EXPECT_THAT(VsdErrors(options, test, Filled(4, 1, 0.0f), truth, diameter_mm),
              ElementsAre(DoubleNear(1.0, 1e-12), DoubleNear(1.0, 1e-12)));
  // Half the truth hidden behind a closer surface (scene at 500 mm, beyond δ): those pixels are
  // in neither visible mask, so a perfect estimate still scores 0; a missing estimate 1.
  DistanceMap occluded_test = test;
  occluded_test.distance_mm[0] = occluded_test.distance_mm[1] = 500.0f;
  EXPECT_THAT(VsdErrors(options, occluded_test, truth, truth, diameter_mm),
              ElementsAre(DoubleNear(0.0, 1e-12), DoubleNear(0.0, 1e-12)));
  // Estimate rendered on only half of the visible truth: error 1/2 at both τ.
  DistanceMap half = truth;
  half.distance_mm[2] = half.distance_mm[3] = 0.0f;
  EXPECT_THAT(VsdErrors(options, test, half, truth, diameter_mm),
              ElementsAre(DoubleNear(0.5, 1e-12), DoubleNear(0.5, 1e-12)));
  // Neither visible anywhere: 1 (BOP).
  EXPECT_THAT(VsdErrors(options, test, Filled(4, 1, 0.0f), Filled(4, 1, 0.0f), diameter_mm),
              ElementsAre(DoubleNear(1.0, 1e-12), DoubleNear(1.0, 1e-12)));
  EXPECT_THROW(VsdErrors(options, Filled(3, 1, 1.0f), truth, truth, diameter_mm),
               std::invalid_argument);
  EXPECT_THROW(VsdErrors(VsdOptions{.delta_mm = 0.0}, test, truth, truth, diameter_mm),
               std::invalid_argument);
}

TEST(RenderDistanceMap, BoxFaceMatchesTheAnalyticDistanceAndDepthConverts) {
  // A 20 × 20 × 10 mm box 500 mm in front of the camera, its front face at z = 495 mm.
  cad::TriangleMesh box;
  for (int i = 0; i < 8; ++i)
    box.vertices_mm.emplace_back(i & 1 ? 10 : -10, i & 2 ? 10 : -10, i & 4 ? 5 : -5);
  box.triangles = {{0, 2, 1},
                   {1, 2, 3},
                   {4, 5, 6},
                   {5, 7, 6},
                   {0, 1, 4},
                   {1, 5, 4},
                   {2, 6, 3},
                   {3, 6, 7},
                   {0, 4, 2},
                   {2, 4, 6},
                   {1, 3, 5},
                   {3, 7, 5}};
  scenes::PinholeCamera camera;
  camera.width_px = 64;
  camera.height_px = 48;
  camera.intrinsics = {800, 800, 31.5, 23.5};
  const CameraRays rays(camera);
  Eigen::Isometry3d cam_from_part = Eigen::Isometry3d::Identity();
  cam_from_part.translation() = Eigen::Vector3d(0, 0, 500);
  const DistanceMap map = RenderDistanceMap(rays, box, cam_from_part);
  constexpr size_t kCentre = size_t{23} * 64 + 31;  // pixel (31, 23)
  ASSERT_EQ(map.width, 64);
  // Pixel (31, 23) is 0.5 px off the axis in x and y: distance 495 / cos of its ray's angle.
  const Eigen::Vector3d ray(-0.5 / 800.0, -0.5 / 800.0, 1.0);
  EXPECT_NEAR(map.distance_mm[kCentre], 495.0 * ray.norm(), 1e-3);
  EXPECT_EQ(map.distance_mm[0], 0.0f);  // the corner ray misses (the box spans about ±16 px)
  // A depth PNG of z = 495 mm everywhere becomes the same distance along the rays.
  scenes::DepthImage depth = scenes::MakeImage<std::uint16_t>(64, 48);
  for (auto& value : depth.pixels) value = 4950;
  const DistanceMap from_depth = DistanceMapFromDepth(rays, depth, 0.1);
  EXPECT_NEAR(from_depth.distance_mm[kCentre], 495.0 * ray.norm(), 1e-3);
  camera.world_from_cam.translation().x() = 1.0;
  EXPECT_THROW(RenderDistanceMap(CameraRays(camera), box, cam_from_part), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::sim
