#include "scenes/scene_geometry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "cad/ply_io.h"
#include "cad/triangle_mesh.h"
#include "scenes/placement.h"
#include "tests/testing/eigen_matchers.h"
#include "tests/testing/temp_folder.h"

namespace palletlab::scenes {
namespace {

using palletlab::testing::IsNear;
using palletlab::testing::IsometryNear;
using ::testing::HasSubstr;

PlacedPart Catalogue(const std::string& name, int pose, double yaw_deg, const Eigen::Vector2d& xy) {
  PlacedPart p;
  p.part = name;
  p.stable_pose = pose;
  p.yaw_deg = yaw_deg;
  p.xy_mm = xy;
  return p;
}

TEST(ResolveScene, StablePosePlacementMatchesWorldFromPartOnPallet) {
  Scene scene = DefaultScene();
  scene.parts.push_back(Catalogue("l_bracket", 1, 30.0, {40, -20}));
  PlacedPart explicit_pose;
  explicit_pose.part = "pin";
  explicit_pose.material = "brass";
  Eigen::Isometry3d world_from_pin = Eigen::Isometry3d::Identity();
  world_from_pin.translation() << 5, 6, 7;
  explicit_pose.world_from_part = world_from_pin;
  scene.parts.push_back(explicit_pose);

  PartResolver resolver(ResolveOptions{});
  const ResolvedScene resolved = ResolveScene(resolver, scene);
  ASSERT_EQ(resolved.parts.size(), 2u);
  const ResolvedPart& bracket = resolved.parts[0];
  EXPECT_EQ(bracket.part->name, "l_bracket");
  EXPECT_EQ(bracket.placement_index, 0);
  EXPECT_EQ(bracket.material, DefaultMaterialName(bracket.part->material));
  ASSERT_GE(bracket.stable_poses.size(), 2u);
  // Sorted as ComputeStablePoses returns them.
  const std::vector<cad::StablePose> direct =
      cad::ComputeStablePoses(cad::StablePoseOptions{}, bracket.part->mesh);
  ASSERT_EQ(direct.size(), bracket.stable_poses.size());
  for (size_t k = 0; k < direct.size(); ++k) {
    EXPECT_NEAR(direct[k].probability, bracket.stable_poses[k].probability, 1e-12);
  }
  EXPECT_THAT(
      bracket.world_from_part,
      IsometryNear(WorldFromPartOnPallet(
                       direct[1].rest_from_part, 30.0 * std::numbers::pi / 180.0, {40, -20}),
                   1e-12,
                   1e-9));
  // The lowest point of the placed part is on the pallet top.
  EXPECT_NEAR(
      cad::BoundingBox(cad::Transformed(bracket.part->mesh, bracket.world_from_part)).min_mm.z(),
      0.0,
      1e-9);

  const ResolvedPart& pin = resolved.parts[1];
  EXPECT_EQ(pin.material, "brass");
  EXPECT_THAT(pin.world_from_part, IsometryNear(world_from_pin, 0.0, 0.0));
  EXPECT_EQ(pin.part->obj_id, 7);  // catalogue order: pin is the seventh part

  // The pallet slab: top at z = 0, thickness below, size as given.
  const cad::AxisAlignedBox pallet = cad::BoundingBox(resolved.pallet_mesh_in_world);
  EXPECT_THAT(pallet.min_mm, IsNear(Eigen::Vector3d(-200, -200, -20), 1e-12));
  EXPECT_THAT(pallet.max_mm, IsNear(Eigen::Vector3d(200, 200, 0), 1e-12));
  EXPECT_TRUE(cad::IsClosedManifold(resolved.pallet_mesh_in_world));
  EXPECT_NEAR(cad::Volume(resolved.pallet_mesh_in_world), 400.0 * 400.0 * 20.0, 1e-6);
}

TEST(PartResolver, CachesPartsByName) {
  PartResolver resolver(ResolveOptions{});
  const auto first = resolver.Catalogue("sleeve");
  const auto second = resolver.Catalogue("sleeve");
  EXPECT_EQ(first.get(), second.get());
  Scene scene = DefaultScene();
  for (int i = 0; i < 3; ++i) scene.parts.push_back(Catalogue("sleeve", 0, 0, {60.0 * i, 0}));
  const ResolvedScene resolved = ResolveScene(resolver, scene);
  for (const ResolvedPart& part : resolved.parts) EXPECT_EQ(part.part.get(), first->part.get());
}

TEST(ResolveScene, StablePoseOutOfRangeNamesTheFieldAndTheCount) {
  Scene scene = DefaultScene();
  scene.parts.push_back(Catalogue("small_block", 0, 0, {0, 0}));
  scene.parts.push_back(Catalogue("small_block", 99, 0, {80, 0}));
  PartResolver resolver(ResolveOptions{});
  const size_t count = resolver.Catalogue("small_block")->stable_poses.size();
  try {
    ResolveScene(resolver, scene);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("parts[1].stable_pose"));
    EXPECT_THAT(e.what(), HasSubstr("has " + std::to_string(count) + " stable poses"));
  }
}

TEST(ResolveScene, UnknownCataloguePartNamesTheField) {
  Scene scene = DefaultScene();
  scene.parts.push_back(Catalogue("no_such_part", 0, 0, {0, 0}));
  EXPECT_THROW(
      {
        try {
          ResolveScene(ResolveOptions{}, scene);
        } catch (const std::invalid_argument& e) {
          EXPECT_THAT(e.what(), HasSubstr("parts[0].part"));
          throw;
        }
      },
      std::invalid_argument);
}

TEST(ResolveScene, MeshFilePartGetsFeaturesSymmetriesAndAnIdAfterTheCatalogue) {
  const palletlab::testing::TempFolder temp("scene_geometry");
  const std::filesystem::path& folder = temp.Path();
  // A 40 × 20 × 10 box written in centimetres.
  cad::TriangleMesh box_cm = BoxMesh(Eigen::Vector3d(4, 2, 1));
  cad::WritePly(box_cm, folder / "brick.ply", cad::PlyFormat::kAscii);

  Scene scene = DefaultScene();
  PlacedPart placed;
  placed.mesh_file = "brick.ply";
  placed.mesh_scale_to_mm = 10.0;
  placed.stable_pose = 0;
  scene.parts.push_back(placed);
  scene.parts.push_back(placed);  // the same file again: one part
  placed.xy_mm = {80, 0};
  scene.parts.push_back(placed);

  PartResolver resolver(ResolveOptions{.base_folder = folder});
  const ResolvedScene resolved = ResolveScene(resolver, scene);
  ASSERT_EQ(resolved.parts.size(), 3u);
  const cad::Part& brick = *resolved.parts[0].part;
  EXPECT_EQ(resolved.parts[1].part.get(), &brick);
  EXPECT_EQ(brick.name, "brick");
  EXPECT_EQ(brick.obj_id, static_cast<int>(cad::CatalogueNames().size()) + 1);
  EXPECT_THAT(cad::BoundingBox(brick.mesh).Size(), IsNear(Eigen::Vector3d(40, 20, 10), 1e-4));
  // A box: 12 edges, no circles, the 4 rotations of a cuboid with distinct sides.
  EXPECT_EQ(brick.wireframe.edges.size(), 12u);
  EXPECT_TRUE(brick.wireframe.circles.empty());
  EXPECT_EQ(brick.wireframe.symmetries.discrete.size(), 4u);
  // Most probable stable pose of a 40 × 20 × 10 box: on its largest face, 10 mm high.
  const cad::TriangleMesh placed_mesh =
      cad::Transformed(brick.mesh, resolved.parts[2].world_from_part);
  const cad::AxisAlignedBox box = cad::BoundingBox(placed_mesh);
  EXPECT_NEAR(box.min_mm.z(), 0.0, 1e-4);
  EXPECT_NEAR(box.max_mm.z(), 10.0, 1e-4);
  EXPECT_NEAR((box.min_mm.x() + box.max_mm.x()) / 2, 80.0, 1e-4);
  std::filesystem::remove_all(folder);
}

TEST(ResolveScene, MissingMeshFileNamesTheField) {
  Scene scene = DefaultScene();
  PlacedPart placed;
  placed.mesh_file = "/nonexistent/palletlab/none.ply";
  scene.parts.push_back(placed);
  try {
    ResolveScene(ResolveOptions{}, scene);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("parts[0].mesh_file"));
  }
  // Named, the error says which scene, and keeps its type.
  PartResolver resolver({});
  try {
    ResolveScene(resolver, scene, "frame 3");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::StartsWith("frame 3: parts[0].mesh_file"));
  }
  scene.parts[0].mesh_file.clear();
  scene.parts[0].part = "pin";
  scene.parts[0].stable_pose = 99;
  EXPECT_THROW(ResolveScene(resolver, scene, "a.json"), std::invalid_argument);
}

TEST(ClutterMeshInWorld, BoxAndCylinderFollowTheSizeSemantics) {
  ClutterItem box;
  box.size_mm = {30, 40, 50};
  box.world_from_item.translation() << 10, 0, 25;
  const cad::TriangleMesh box_mesh = ClutterMeshInWorld(box, 0.05);
  EXPECT_TRUE(cad::IsClosedManifold(box_mesh));
  EXPECT_NEAR(cad::Volume(box_mesh), 30.0 * 40 * 50, 1e-6);
  EXPECT_THAT(cad::BoundingBox(box_mesh).min_mm, IsNear(Eigen::Vector3d(-5, -20, 0), 1e-12));

  ClutterItem cylinder;
  cylinder.shape = ClutterShape::kCylinder;
  cylinder.size_mm = {20, 20, 60};  // diameter 20, height 60
  const cad::TriangleMesh cylinder_mesh = ClutterMeshInWorld(cylinder, 0.05);
  EXPECT_TRUE(cad::IsClosedManifold(cylinder_mesh));
  const cad::AxisAlignedBox b = cad::BoundingBox(cylinder_mesh);
  EXPECT_THAT(b.max_mm, IsNear(Eigen::Vector3d(10, 10, 30), 1e-9));
  EXPECT_THAT(b.min_mm, IsNear(Eigen::Vector3d(-10, -10, -30), 1e-9));
  // Inscribed polygon: volume within the sagitta band of π r² h.
  const double exact = std::numbers::pi * 100 * 60;
  EXPECT_LT(cad::Volume(cylinder_mesh), exact);
  EXPECT_GT(cad::Volume(cylinder_mesh), exact - 2 * std::numbers::pi * 10 * 60 * 0.05);
}

}  // namespace
}  // namespace palletlab::scenes
