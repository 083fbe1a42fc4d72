// Ground truth of one view: masks, pixel counts, visible fractions and depth of a box on the
// pallet, rendered at a small size.
#include "sim/ground_truth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "scenes/default_rig.h"
#include "scenes/material.h"
#include "scenes/scene.h"
#include "scenes/scene_geometry.h"
#include "sim/renderer.h"

namespace palletlab::sim {
namespace {

constexpr double kBoxHeightMm = 30.0;

scenes::Scene SmallScene() {
  scenes::Scene scene = scenes::DefaultScene();
  scenes::DefaultRigOptions rig;
  rig.width_px = 96;
  rig.height_px = 80;
  scene.rig = scenes::DefaultRig(rig);
  scene.render.samples_per_pixel = 1;
  return scene;
}

Eigen::Isometry3d At(const Eigen::Vector3d& t_mm) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = t_mm;
  return pose;
}

struct Fixture {
  scenes::Scene scene = SmallScene();
  cad::TriangleMesh box = scenes::BoxMesh(Eigen::Vector3d(40, 40, kBoxHeightMm));
  cad::TriangleMesh occluder = scenes::BoxMesh(Eigen::Vector3d(20, 10, 120));
  std::vector<PlacedMesh> placed;

  explicit Fixture(bool with_occluder) {
    placed.push_back({&box, At({0, 0, kBoxHeightMm / 2}), *scenes::MaterialPreset("steel")});
    // On the cameras' side (−y), tall enough to hide part of the box.
    if (with_occluder)
      placed.push_back({&occluder, At({5, -45, 60}), *scenes::MaterialPreset("steel")});
  }

  ViewGroundTruth Truth() const {
    const RenderInput input = BuildRenderInput(scene, placed);
    const RenderedImage image = RenderImage(input, scene.rig.left, 0);
    const GroundTruthScenes scenes(input, static_cast<int>(placed.size()));
    std::vector<int> obj_ids;
    for (size_t i = 0; i < placed.size(); ++i) obj_ids.push_back(static_cast<int>(i) + 7);
    return ComputeViewGroundTruth(scenes, obj_ids, scene.rig.left, image);
  }
};

void ExpectConsistent(const ViewGroundTruth& truth, int p) {
  const scenes::GtInfo& info = truth.gt_info[p];
  int all = 0, visib = 0, valid = 0;
  for (size_t i = 0; i < truth.masks[p].pixels.size(); ++i) {
    const bool in_mask = truth.masks[p].pixels[i] == 255;
    const bool in_visib = truth.masks_visib[p].pixels[i] == 255;
    EXPECT_TRUE(in_mask || !in_visib) << "visible pixel " << i << " outside the full mask";
    all += in_mask;
    visib += in_visib;
    valid += in_mask && truth.depth.pixels[i] != 0;
  }
  EXPECT_EQ(info.px_count_all, all);
  EXPECT_EQ(info.px_count_visib, visib);
  EXPECT_EQ(info.px_count_valid, valid);
  EXPECT_GT(all, 100);
  EXPECT_DOUBLE_EQ(info.visib_fract, static_cast<double>(visib) / all);
  // The bounding boxes hold their masks.
  EXPECT_GE(info.bbox_obj[2], info.bbox_visib[2]);
  EXPECT_GE(info.bbox_obj[3], info.bbox_visib[3]);
}

TEST(GroundTruth, UnoccludedBoxIsFullyVisible) {
  const Fixture fixture(false);
  const ViewGroundTruth truth = fixture.Truth();
  ASSERT_EQ(truth.gt.size(), 1u);
  EXPECT_EQ(truth.gt[0].obj_id, 7);
  ExpectConsistent(truth, 0);
  EXPECT_DOUBLE_EQ(truth.gt_info[0].visib_fract, 1.0);
  EXPECT_NEAR(truth.gt_info[0].visib_fract_exact, 1.0, 1e-9);
  EXPECT_EQ(truth.gt_info[0].bbox_obj, truth.gt_info[0].bbox_visib);
  // The pose: cam_from_world · world_from_part.
  const Eigen::Isometry3d cam_from_part =
      scenes::CamFromWorld(fixture.scene.rig.left) * At({0, 0, kBoxHeightMm / 2});
  EXPECT_TRUE(truth.gt[0].cam_R_m2c.isApprox(cam_from_part.linear(), 1e-12));
  EXPECT_TRUE(truth.gt[0].cam_t_m2c_mm.isApprox(cam_from_part.translation(), 1e-12));
  EXPECT_EQ(truth.camera.cam_K, scenes::CameraMatrix(fixture.scene.rig.left.intrinsics));
  EXPECT_DOUBLE_EQ(truth.camera.depth_scale, 0.1);
}

TEST(GroundTruth, OccluderLowersBothVisibleFractionsAlike) {
  const Fixture fixture(true);
  const ViewGroundTruth truth = fixture.Truth();
  ASSERT_EQ(truth.gt.size(), 2u);
  ExpectConsistent(truth, 0);
  ExpectConsistent(truth, 1);
  const scenes::GtInfo& box = truth.gt_info[0];
  EXPECT_LT(box.visib_fract, 0.95);
  EXPECT_GT(box.visib_fract, 0.2);
  // Pixel-centre counting and 4 × 4 sub-pixel sampling of the same silhouettes: they differ by
  // the boundary pixels only.
  EXPECT_NEAR(box.visib_fract_exact, box.visib_fract, 0.05);
  EXPECT_LT(box.px_count_visib, box.px_count_all);
}

TEST(GroundTruth, DepthOfTheTopFaceMatchesThePlane) {
  const Fixture fixture(false);
  const ViewGroundTruth truth = fixture.Truth();
  const scenes::PinholeCamera& camera = fixture.scene.rig.left;
  const Eigen::Isometry3d cam_from_world = scenes::CamFromWorld(camera);
  int checked = 0;
  for (int y = 0; y < camera.height_px; ++y) {
    for (int x = 0; x < camera.width_px; ++x) {
      const auto ray = scenes::BackProjectRay(camera, Eigen::Vector2d(x, y));
      ASSERT_TRUE(ray);
      const double s = (kBoxHeightMm - ray->origin_in_world.z()) / ray->direction_in_world.z();
      const Eigen::Vector3d point = ray->origin_in_world + s * ray->direction_in_world;
      if (std::abs(point.x()) > 19 || std::abs(point.y()) > 19) continue;  // off the top face
      ASSERT_EQ(truth.masks_visib[0].At(x, y), 255);
      const double depth_mm = (cam_from_world * point).z();
      // PNG units of 0.1 mm: rounding error at most 0.05 mm, plus 0.01 mm of ray tracing.
      EXPECT_NEAR(truth.depth.At(x, y) * 0.1, depth_mm, 0.05 + 0.01) << x << ", " << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

TEST(GroundTruth, RejectsBadOptions) {
  GroundTruthOptions options;
  options.exact_samples_per_axis = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  options.depth_scale = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::sim
