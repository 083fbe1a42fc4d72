#include "scenes/scene_validation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>

#include "cad/part_catalogue.h"
#include "scenes/default_rig.h"
#include "scenes/scene_geometry.h"

namespace palletlab::scenes {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

PlacedPart Catalogue(const std::string& name, int pose, double yaw_deg, const Eigen::Vector2d& xy) {
  PlacedPart p;
  p.part = name;
  p.stable_pose = pose;
  p.yaw_deg = yaw_deg;
  p.xy_mm = xy;
  return p;
}

// A part at an explicit pose: part frame axes along the world's, origin at `position`.
PlacedPart At(const std::string& name, const Eigen::Vector3d& position) {
  PlacedPart p;
  p.part = name;
  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
  world_from_part.translation() = position;
  p.world_from_part = world_from_part;
  return p;
}

// Resolver shared by the tests of this file, so every part is built once.
PartResolver& Resolver() {
  static PartResolver resolver(ResolveOptions{});
  return resolver;
}

std::vector<SceneProblem> Problems(const Scene& scene, const SceneValidationOptions& options = {}) {
  return FindSceneProblems(options, scene, ResolveScene(Resolver(), scene));
}

// The default scene with three catalogue parts in stable poses, well apart.
Scene ValidScene() {
  Scene scene = DefaultScene();
  scene.parts.push_back(Catalogue("small_block", 0, 10.0, {-70, 0}));
  scene.parts.push_back(Catalogue("pin", 0, 0.0, {0, 60}));
  scene.parts.push_back(Catalogue("l_bracket", 0, 45.0, {60, -30}));
  return scene;
}

// small_block is 30 × 20 × 15 mm about its frame's origin (part_catalogue.cpp).
constexpr double kBlockHalfHeight = 7.5;

TEST(FindSceneProblems, ValidSceneHasNone) { EXPECT_THAT(Problems(ValidScene()), IsEmpty()); }

TEST(FindSceneProblems, OverlappingParts) {
  Scene scene = ValidScene();
  scene.parts.push_back(At("small_block", {-60, 0, kBlockHalfHeight}));  // 10 mm into parts[0]
  EXPECT_THAT(Problems(scene), ElementsAre(SceneProblem{"parts[3]", "intersects parts[0]"}));
}

TEST(FindSceneProblems, TwoPartsInTheSamePlaceIntersect) {
  // No triangles cross (they coincide) and every surface sample lies on the other's surface.
  Scene scene = ValidScene();
  scene.parts.push_back(scene.parts[2]);  // the L bracket, twice
  scene.parts.push_back(scene.parts[1]);  // the pin, twice
  EXPECT_THAT(Problems(scene),
              ElementsAre(SceneProblem{"parts[3]", "intersects parts[2]"},
                          SceneProblem{"parts[4]", "intersects parts[1]"}));
}

TEST(FindSceneProblems, PartInsideClutterIsAnIntersection) {
  // No triangles cross: the clutter box contains the block.
  Scene scene = DefaultScene();
  scene.parts.push_back(At("small_block", {0, 0, kBlockHalfHeight}));
  ClutterItem crate;
  crate.size_mm = {100, 100, 100};
  crate.world_from_item.translation() << 0, 0, 50;
  scene.clutter.push_back(crate);
  EXPECT_THAT(Problems(scene), ElementsAre(SceneProblem{"parts[0]", "intersects clutter[0]"}));
}

TEST(FindSceneProblems, AlignedPartsOverlappingByLessThanAFace) {
  // Every face of the overlap lies in a face plane of one of the blocks, so no triangle pair
  // crosses transversally; points sampled on the faces find the overlap.
  Scene scene = DefaultScene();
  scene.parts.push_back(At("small_block", {-15, 0, kBlockHalfHeight}));
  scene.parts.push_back(At("small_block", {14.5, 5, kBlockHalfHeight}));
  EXPECT_THAT(Problems(scene), ElementsAre(SceneProblem{"parts[1]", "intersects parts[0]"}));
}

TEST(FindSceneProblems, PartSunkIntoThePallet) {
  Scene scene = ValidScene();
  scene.parts[1] = At("small_block", {0, 60, kBlockHalfHeight - 1.0});
  EXPECT_THAT(Problems(scene),
              ElementsAre(SceneProblem{"parts[1]", "sinks 1.000 mm into the pallet"}));
}

TEST(FindSceneProblems, PartFloating) {
  Scene scene = ValidScene();
  scene.parts[1] = At("small_block", {0, 60, kBlockHalfHeight + 5.0});
  EXPECT_THAT(Problems(scene),
              ElementsAre(SceneProblem{
                  "parts[1]", "floats 5.000 mm above the pallet and rests on no other part"}));
}

TEST(FindSceneProblems, PartHangingOffTheEdge) {
  Scene scene = ValidScene();
  scene.pallet.size_mm = {250, 250};
  scene.parts[1] = At("small_block", {120, 60, kBlockHalfHeight});  // x up to 135 > 125
  EXPECT_THAT(Problems(scene),
              ElementsAre(SceneProblem{"parts[1]", "hangs 10.000 mm off the pallet"}));
}

TEST(FindSceneProblems, PartsTouchingExactlyAndStackedAreAllowed) {
  Scene scene = DefaultScene();
  scene.parts.push_back(At("small_block", {-15, 0, kBlockHalfHeight}));
  scene.parts.push_back(At("small_block", {15, 0, kBlockHalfHeight}));       // side by side
  scene.parts.push_back(At("small_block", {0, 20, kBlockHalfHeight}));       // against both
  scene.parts.push_back(At("small_block", {-15, 0, 3 * kBlockHalfHeight}));  // on parts[0]
  EXPECT_THAT(Problems(scene), IsEmpty());
  // Within the tolerance of touching is touching too; beyond it is an intersection.
  scene.parts[1] = At("small_block", {15 - 0.005, 0, kBlockHalfHeight});
  EXPECT_THAT(Problems(scene), IsEmpty());
  scene.parts[1] = At("small_block", {15 - 0.5, 0, kBlockHalfHeight});
  // parts[2] and parts[3] still only touch parts[1] (coplanar faces).
  EXPECT_THAT(Problems(scene), ElementsAre(SceneProblem{"parts[1]", "intersects parts[0]"}));
}

TEST(FindSceneProblems, CameraLookingAwayFromThePallet) {
  Scene scene = DefaultScene();
  scene.rig.left.world_from_cam.linear() =
      scene.rig.left.world_from_cam.linear() *
      Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_THAT(Problems(scene),
              ElementsAre(SceneProblem{"rig.left", "the pallet centre is behind the camera"}));
  // With a part, the camera must see the part instead, which is also out of its view.
  scene.parts.push_back(Catalogue("pin", 0, 0, {0, 0}));
  EXPECT_THAT(Problems(scene),
              ElementsAre(SceneProblem{"rig.left", "the parts' centre is behind the camera"},
                          SceneProblem{"parts[0]", "is outside the left camera's view"}));
}

TEST(FindSceneProblems, CameraSeeingTooLittleOfThePallet) {
  // The default rig frames a 250 mm square; asking for all of the 400 mm pallet fails both.
  const SceneValidationOptions options{.view_region_mm = 400.0, .min_visible_pallet_fraction = 1.0};
  const std::vector<SceneProblem> problems = Problems(DefaultScene(), options);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].field, "rig.left");
  EXPECT_EQ(problems[1].field, "rig.right");
  EXPECT_THAT(problems[0].message, HasSubstr("of the 400 x 400 mm region"));
}

TEST(FindSceneProblems, PartOutsideBothCameras) {
  Scene scene = DefaultScene();
  scene.pallet.size_mm = {1000, 1000};
  scene.parts.push_back(Catalogue("pin", 0, 0, {400, 0}));
  const std::vector<SceneProblem> problems = Problems(scene);
  ASSERT_EQ(problems.size(), 4u) << ::testing::PrintToString(problems);
  EXPECT_EQ(problems[0].field, "rig.left");
  EXPECT_THAT(problems[0].message, HasSubstr("the parts' centre projects outside the image"));
  EXPECT_EQ(problems[1].field, "rig.right");
  EXPECT_EQ(problems[2], (SceneProblem{"parts[0]", "is outside the left camera's view"}));
  EXPECT_EQ(problems[3], (SceneProblem{"parts[0]", "is outside the right camera's view"}));
}

TEST(FindSceneProblems, CloseUpRigFramedForThePartsPasses) {
  // A rig framed for a 100 mm square sees about half of the 200 mm region around the pallet
  // centre: an empty scene fails, but with parts the region to see is the parts' footprint.
  Scene scene = DefaultScene();
  DefaultRigOptions close_up;
  close_up.region_mm = 100.0;
  scene.rig = DefaultRig(close_up);
  const std::vector<SceneProblem> empty = Problems(scene);
  ASSERT_EQ(empty.size(), 2u) << ::testing::PrintToString(empty);
  EXPECT_THAT(empty[0].message, HasSubstr("mm region around the pallet centre"));
  scene.parts.push_back(Catalogue("small_block", 0, 0, {0, 0}));
  scene.parts.push_back(Catalogue("small_block", 0, 0, {30, 20}));
  EXPECT_THAT(Problems(scene), IsEmpty());
  // Parts spread beyond what the rig frames: the region is at most the 200 mm square, around
  // the parts, and too little of it is in view.
  scene.parts.push_back(Catalogue("small_block", 0, 0, {-90, -90}));
  scene.parts.push_back(Catalogue("small_block", 0, 0, {90, 90}));
  const std::vector<SceneProblem> spread = Problems(scene);
  ASSERT_FALSE(spread.empty());
  EXPECT_EQ(spread[0].field, "rig.left");
  EXPECT_THAT(spread[0].message, HasSubstr("mm region around the parts"));
}

TEST(FindSceneProblems, Clutter) {
  Scene scene = ValidScene();
  ClutterItem resting;  // a 50 mm cube on the pallet, clear of the parts
  resting.world_from_item.translation() << -60, -80, 25;
  scene.clutter.push_back(resting);
  EXPECT_THAT(Problems(scene), IsEmpty());
  ClutterItem sunk = resting;  // 2 mm into the pallet
  sunk.world_from_item.translation() << 0, -80, 23;
  ClutterItem on_part;  // a cylinder through parts[0]
  on_part.shape = ClutterShape::kCylinder;
  on_part.size_mm = {10, 10, 40};
  on_part.world_from_item.translation() << -70, 0, 20;
  scene.clutter.push_back(sunk);
  scene.clutter.push_back(on_part);
  EXPECT_THAT(Problems(scene),
              ElementsAre(SceneProblem{"parts[0]", "intersects clutter[2]"},
                          SceneProblem{"clutter[1]", "intersects the pallet"}));
}

TEST(FindSceneProblems, LightsInsideSolids) {
  Scene scene = ValidScene();
  Light led;
  led.type = LightType::kPoint;
  led.radius_mm = 1.0;
  led.position_mm = {-70, 0, 5};  // inside the block parts[0]
  scene.lights.push_back(led);
  led.position_mm = {150, 150, -10};  // inside the pallet slab
  scene.lights.push_back(led);
  const int n = static_cast<int>(scene.lights.size());
  EXPECT_THAT(
      Problems(scene),
      ElementsAre(SceneProblem{"lights[" + std::to_string(n - 2) + "]", "lies inside parts[0]"},
                  SceneProblem{"lights[" + std::to_string(n - 1) + "]", "lies inside the pallet"}));
}

TEST(ValidateScenes, ThrowsListingEveryProblem) {
  Scene scene = ValidScene();
  scene.parts[1] = At("small_block", {0, 60, kBlockHalfHeight + 5.0});
  scene.parts[2] = At("small_block", {-60, 0, kBlockHalfHeight});
  const ResolvedScene resolved = ResolveScene(Resolver(), scene);
  try {
    ValidateScenes({}, {{"s.json", &scene, &resolved}}, "stop");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("2 problems in 1 scene"));
    EXPECT_THAT(e.what(), HasSubstr("parts[1]: floats 5.000 mm"));
    EXPECT_THAT(e.what(), HasSubstr("parts[2]: intersects parts[0]"));
  }
}

TEST(ValidateScenes, NamesEachSceneAndListsAtMostTwentyProblems) {
  const Scene valid = ValidScene();
  Scene floating = ValidScene();
  floating.parts[1] = At("small_block", {0, 60, kBlockHalfHeight + 5.0});
  // 22 blocks floating in one place: each floats and intersects those before it.
  Scene many = ValidScene();
  many.parts.assign(22, At("small_block", {0, 0, kBlockHalfHeight + 5.0}));
  const ResolvedScene rv = ResolveScene(Resolver(), valid);
  const ResolvedScene rf = ResolveScene(Resolver(), floating);
  EXPECT_NO_THROW(ValidateScenes({}, {{"a.json", &valid, &rv}}, "nothing was written"));
  try {
    ValidateScenes(
        {}, {{"a.json", &valid, &rv}, {"frame 7", &floating, &rf}}, "nothing was written");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("1 problem in 1 scene"));
    EXPECT_THAT(e.what(), HasSubstr("nothing was written:\n  frame 7: parts[1]: floats 5.000 mm"));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("a.json")));
  }
  const ResolvedScene rm = ResolveScene(Resolver(), many);
  try {
    ValidateScenes({}, {{"m.json", &many, &rm}, {"f.json", &floating, &rf}}, "stop");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    ASSERT_GT(Problems(many).size(), 20U);
    EXPECT_THAT(
        what,
        ::testing::StartsWith(std::to_string(Problems(many).size() + 1) + " problems in 2 scenes"));
    EXPECT_EQ(std::count(what.begin(), what.end(), '\n'), 21) << what;  // 20 listed, "and more"
    EXPECT_THAT(what, HasSubstr("more"));
    EXPECT_THAT(what, ::testing::Not(HasSubstr("f.json")));  // beyond the twenty
  }
}

TEST(SceneValidationOptions, CheckNamesTheField) {
  EXPECT_THROW(SceneValidationOptions{.contact_tolerance_mm = 0}.Check(), std::invalid_argument);
  EXPECT_THROW(SceneValidationOptions{.view_grid_points = 1}.Check(), std::invalid_argument);
  EXPECT_THROW(SceneValidationOptions{.min_visible_pallet_fraction = 1.5}.Check(),
               std::invalid_argument);
}

TEST(FindSceneProblems, EveryCataloguePartInEveryStablePoseAtTheCentreIsValid) {
  for (const std::string& name : cad::CatalogueNames()) {
    const auto model = Resolver().Catalogue(name);
    for (size_t pose = 0; pose < model->stable_poses.size(); ++pose) {
      Scene scene = DefaultScene();
      scene.parts.push_back(Catalogue(name, static_cast<int>(pose), 0, {0, 0}));
      const ResolvedScene resolved = ResolveScene(Resolver(), scene);
      const cad::AxisAlignedBox box = cad::BoundingBox(
          cad::Transformed(resolved.parts[0].part->mesh, resolved.parts[0].world_from_part));
      EXPECT_GE(box.min_mm.z(), -1e-6) << name << " pose " << pose;
      EXPECT_NEAR(box.min_mm.z(), 0.0, 1e-6) << name << " pose " << pose;
      EXPECT_THAT(FindSceneProblems({}, scene, resolved), IsEmpty()) << name << " pose " << pose;
    }
  }
}

// Timing of 30 parts (reported, not asserted): spread out on a large pallet, and packed so that
// every neighbour touches (the worst case: every neighbouring pair gets the full triangle test).
TEST(FindSceneProblems, ThirtyPartsTiming) {
  const std::vector<std::string> names = cad::CatalogueNames();
  Scene spread = DefaultScene();
  spread.pallet.size_mm = {1200, 1000};
  for (int i = 0; i < 30; ++i) {
    const int column = i % 6;
    const int row = i / 6;
    spread.parts.push_back(Catalogue(names[static_cast<size_t>(i) % names.size()],
                                     0,
                                     17.0 * i,
                                     {-500 + 200.0 * column, -400 + 200.0 * row}));
  }
  Scene packed = DefaultScene();
  for (int i = 0; i < 30; ++i) {
    const int column = i % 6;
    const int row = i / 6;
    packed.parts.push_back(
        At("small_block", {-75 + 30.0 * column, -40 + 20.0 * row, kBlockHalfHeight}));
  }
  // Finely tessellated upright pins (about 1.8k triangles each), each touching its neighbours
  // along a line of vertices: every neighbouring pair gets the full triangle test.
  PartResolver fine(ResolveOptions{.catalogue = {.max_sagitta_mm = 0.0005}});
  const cad::AxisAlignedBox pin_box = cad::BoundingBox(fine.Catalogue("pin")->part->mesh);
  const double d = pin_box.Size().x();
  Scene pins = DefaultScene();
  for (int i = 0; i < 30; ++i) {
    const int column = i % 6;
    const int row = i / 6;
    pins.parts.push_back(At("pin", {d * (column - 2.5), d * (row - 2), -pin_box.min_mm.z()}));
  }
  const SceneValidationOptions options{.require_parts_in_view = false};
  for (const auto& [scene, label] : {std::pair<const Scene*, const char*>{&spread, "spread"},
                                     {&packed, "packed"},
                                     {&pins, "fine_pins"}}) {
    const ResolvedScene resolved = ResolveScene(scene == &pins ? fine : Resolver(), *scene);
    size_t triangles = 0;
    for (const ResolvedPart& p : resolved.parts) triangles += p.part->mesh.triangles.size();
    const auto start = std::chrono::steady_clock::now();
    const std::vector<SceneProblem> problems = FindSceneProblems(options, *scene, resolved);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::cout << "[ timing ] 30 parts " << label << ", " << triangles
              << " triangles: FindSceneProblems " << ms << " ms\n";
    ::testing::Test::RecordProperty(std::string("validate_30_") + label + "_ms",
                                    std::to_string(ms));
    EXPECT_THAT(problems, IsEmpty()) << label;
  }
}

}  // namespace
}  // namespace palletlab::scenes
