#include "scenes/scene_json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/testing/temp_folder.h"

namespace palletlab::scenes {
namespace {

using ::testing::HasSubstr;

// A scene that sets every kind of field away from its default.
Scene RichScene() {
  Scene scene = DefaultScene();
  scene.pallet.size_mm << 500.25, 300.125;
  scene.pallet.slots.push_back({Eigen::Vector2d(10, -20), Eigen::Vector2d(70, 40), 15.0});
  PlacedPart a;
  a.part = "l_bracket";
  a.stable_pose = 1;
  a.yaw_deg = 1.0 / 3.0;
  a.xy_mm << 12.5, -0.1;
  a.material = "aluminium";
  PlacedPart b;
  b.mesh_file = "meshes/engine.glb";
  b.mesh_scale_to_mm = 1000.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.3, 0.9).normalized()));
  pose.translation() << 1e-3, 2.0 / 7.0, 30;
  b.world_from_part = pose;
  scene.parts = {a, b};
  scene.clutter.push_back({ClutterShape::kCylinder, Eigen::Vector3d(20, 20, 80), pose, "black"});
  Light point;
  point.type = LightType::kPoint;
  point.radius_mm = 2.5;
  scene.lights.push_back(point);
  scene.sensor.read_noise_electrons = 3.3;
  scene.sensor.rgb = true;
  scene.render.seed = 18446744073709551615ull;
  scene.render.regularise_roughness = 0.3;
  scene.render.roulette_start_depth = 2;
  scene.render.straight_through_glass = false;
  scene.render.indirect_clamp = 2.5;
  scene.render.adaptive_max_samples_per_pixel = 64;
  scene.render.adaptive_noise_grey = 6.5;
  Material polished = *MaterialPreset("steel");
  polished.roughness = 0.05;
  polished.anisotropy = 0.5;
  polished.grain = Grain::kAroundZ;
  scene.materials["polished"] = polished;
  scene.parts[0].material = "polished";
  scene.rig.left.distortion.k1 = -0.1;
  return scene;
}

TEST(SceneJson, WriteThenReadIsExact) {
  const Scene scene = RichScene();
  const std::string text = SceneToJson(scene);
  const Scene back = SceneFromJson(text, "rich.json");
  EXPECT_EQ(SceneToJson(back), text);
  ASSERT_EQ(back.parts.size(), 2u);
  EXPECT_EQ(back.parts[0].yaw_deg, 1.0 / 3.0);
  ASSERT_TRUE(back.parts[1].world_from_part.has_value());
  EXPECT_EQ(back.parts[1].world_from_part->matrix(), scene.parts[1].world_from_part->matrix());
  EXPECT_EQ(back.render.seed, scene.render.seed);
  EXPECT_EQ(back.render.regularise_roughness, 0.3);
  EXPECT_EQ(back.render.roulette_start_depth, 2);
  EXPECT_FALSE(back.render.straight_through_glass);
  EXPECT_EQ(back.render.indirect_clamp, 2.5);
  EXPECT_EQ(back.render.adaptive_max_samples_per_pixel, 64);
  EXPECT_EQ(back.render.adaptive_noise_grey, 6.5);
  EXPECT_EQ(back.materials.at("polished"), scene.materials.at("polished"));
  EXPECT_EQ(back.rig.left.world_from_cam.matrix(), scene.rig.left.world_from_cam.matrix());
}

TEST(SceneJson, EmptyObjectIsTheDefaultScene) {
  EXPECT_EQ(SceneToJson(SceneFromJson("{}", "empty.json")), SceneToJson(DefaultScene()));
}

std::string ErrorOf(const std::string& text) {
  try {
    SceneFromJson(text, "bad.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(SceneJson, ErrorsNameTheFileThePathAndTheProblem) {
  EXPECT_THAT(ErrorOf(R"({"parts": [{"part": "pin", "yaw": 3}]})"),
              HasSubstr("bad.json: /parts/0/yaw: unknown key 'yaw'"));
  EXPECT_THAT(ErrorOf(R"({"parts": [{"part": "pin", "yaw_deg": "3"}]})"),
              HasSubstr("bad.json: /parts/0/yaw_deg: expected a number, got a string"));
  EXPECT_THAT(ErrorOf(R"({"parts": [{"yaw_deg": 3}]})"),
              HasSubstr("bad.json: /parts/0: give exactly one of 'part'"));
  EXPECT_THAT(ErrorOf(R"({"parts": [{"part": "pin"}, {"part": "flangee"}]})"),
              HasSubstr("bad.json: /parts/1/part: unknown catalogue part 'flangee' (known: "
                        "small_block, stepped_block"));
  EXPECT_THAT(ErrorOf(R"({"lights": [{"type": "laser"}]})"),
              HasSubstr("bad.json: /lights/0/type: unknown value 'laser'"));
  EXPECT_THAT(ErrorOf(R"({"pallet": {"size_mm": [-1, 300]}})"),
              HasSubstr("bad.json: pallet.size_mm must be positive"));
  // A slot centred on the pallet but larger than it, or turned so that a corner leaves it.
  EXPECT_THAT(ErrorOf(R"({"pallet": {"size_mm": [400, 400],
                                     "slots": [{"centre_mm": [0, 0], "size_mm": [500, 60]}]}})"),
              HasSubstr("bad.json: pallet.slots[0] reaches off the pallet"));
  EXPECT_THAT(ErrorOf(R"({"pallet": {"size_mm": [400, 400],
                                     "slots": [{"centre_mm": [0, 0], "size_mm": [60, 60]},
                                               {"centre_mm": [170, 0], "size_mm": [60, 60],
                                                "yaw_deg": 45}]}})"),
              HasSubstr("bad.json: pallet.slots[1] reaches off the pallet"));
  // Beyond any camera, and beyond what the shot noise's draw and the blur's kernel can take.
  EXPECT_THAT(ErrorOf(R"({"sensor": {"full_well_electrons": 1e25}})"),
              HasSubstr("bad.json: sensor.full_well_electrons must lie in [1, 1e9]"));
  EXPECT_THAT(ErrorOf(R"({"sensor": {"defocus_blur_px": 1e9}})"),
              HasSubstr("bad.json: sensor.defocus_blur_px must lie in [0, 100]"));
  EXPECT_THAT(ErrorOf(R"({"rig": {"left": {"fx": -5}}})"), HasSubstr("bad.json: /rig/left"));
  EXPECT_THAT(ErrorOf(R"({"rig": {"left": {"distortion": [0, 0]}}})"),
              HasSubstr("/rig/left/distortion: expected 5 numbers"));
  EXPECT_THAT(ErrorOf(R"({"materials": {"m": {"base": "unobtainium"}}})"),
              HasSubstr("/materials/m/base: unknown material preset 'unobtainium'"));
  EXPECT_THAT(ErrorOf(R"({"materials": {"m": {"grain": "around_y"}}})"),
              HasSubstr("/materials/m/grain: unknown value 'around_y'"));
  EXPECT_THAT(ErrorOf(R"({"parts": [{"part": "pin", "material": "stell"}]})"),
              HasSubstr("parts[0].material: unknown material 'stell'"));
  EXPECT_THAT(ErrorOf(R"({"lights": []})"), HasSubstr("at least one light"));
  // Sizes and places beyond 100 m are typos: they would overflow into inf and NaN pixels.
  EXPECT_THAT(ErrorOf(R"({"lights": [{"type": "rectangle", "size_mm": [1e300, 100]}]})"),
              HasSubstr("bad.json: lights[0].size_mm must be positive (at most 1e5 mm)"));
  EXPECT_THAT(ErrorOf(R"({"lights": [{"type": "tube", "length_mm": 2e5}]})"),
              HasSubstr("bad.json: lights[0].radius_mm and .length_mm must be positive"));
  EXPECT_THAT(ErrorOf(R"({"lights": [{"type": "point", "radius_mm": 1e300}]})"),
              HasSubstr("bad.json: lights[0].radius_mm must be positive"));
  EXPECT_THAT(ErrorOf(R"({"lights": [{"type": "point", "position_mm": [0, 0, 1e300]}]})"),
              HasSubstr("bad.json: lights[0].position_mm must be finite (at most 1e5 mm)"));
  EXPECT_THAT(ErrorOf(R"({"clutter": [{"size_mm": [50, 1e300, 50]}]})"),
              HasSubstr("bad.json: clutter[0].size_mm must be positive (at most 1e5 mm)"));
  EXPECT_THAT(ErrorOf(R"({"pallet": {"thickness_mm": 1e300}})"),
              HasSubstr("bad.json: pallet.thickness_mm must be positive (at most 1e5 mm)"));
  EXPECT_THAT(ErrorOf(R"({"render": {"samples_per_pixel": 0}})"),
              HasSubstr("render.samples_per_pixel"));
  EXPECT_THAT(ErrorOf(R"({"render": {"regularise_roughness": 1.5}})"),
              HasSubstr("bad.json: render.regularise_roughness must lie in [0, 1]"));
  EXPECT_THAT(ErrorOf(R"({"render": {"roulette_start_depth": -1}})"),
              HasSubstr("bad.json: render.roulette_start_depth must be >= 0"));
  EXPECT_THAT(ErrorOf(R"({"render": {"straight_through_glass": 1}})"),
              HasSubstr("bad.json: /render/straight_through_glass: expected"));
  EXPECT_THAT(ErrorOf(R"({"render": {"adaptive_max_samples_per_pixel": -1}})"),
              HasSubstr("bad.json: render.adaptive_max_samples_per_pixel must lie in [0, 65536]"));
  EXPECT_THAT(ErrorOf(R"({"render": {"adaptive_noise_grey": 0}})"),
              HasSubstr("bad.json: render.adaptive_noise_grey must be finite and positive"));
  EXPECT_THAT(ErrorOf(R"({"render": {"adaptive_noise": 3}})"), HasSubstr("adaptive_noise"));
  EXPECT_THAT(ErrorOf(R"({"render": {"indirect_clamp": -1}})"),
              HasSubstr("bad.json: render.indirect_clamp must be finite and >= 0"));
  EXPECT_THAT(ErrorOf(R"({"render": {"indirect_clamp": "off"}})"),
              HasSubstr("bad.json: /render/indirect_clamp: expected a number, got a string"));
  EXPECT_THAT(
      ErrorOf(
          R"({"parts": [{"part": "pin", "world_from_part": {"R": [1,0,0,0,1,0,0,0,1], "t": [0,0,0]}, "yaw_deg": 4}]})"),
      HasSubstr("not both"));
}

TEST(SceneJson, MaterialsCanStartFromAPreset) {
  const Scene scene =
      SceneFromJson(R"({"materials": {"shiny": {"base": "steel", "roughness": 0.01}}})", "m.json");
  Material expected = *MaterialPreset("steel");
  expected.roughness = 0.01;
  EXPECT_EQ(scene.materials.at("shiny"), expected);
}

TEST(SceneJson, PrintedSheetsRoundTripAndBadFieldsAreNamed) {
  Scene scene = DefaultScene();
  PrintedSheet on_pallet;
  on_pallet.xy_mm << 12.5, -3.25;
  on_pallet.yaw_deg = 1.0 / 3.0;
  on_pallet.circles = {{Eigen::Vector2d(-40, 10), 14.85}, {Eigen::Vector2d(40, 10), 19.8}};
  PrintedSheet posed;
  posed.size_mm << 210, 148;
  posed.thickness_mm = 0.2;
  posed.ink_material = "pallet";
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.rotate(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  pose.translation() << 1, 2, 3;
  posed.world_from_sheet = pose;
  scene.printed_sheets = {on_pallet, posed};
  const std::string text = SceneToJson(scene);
  const Scene back = SceneFromJson(text, "sheets.json");
  EXPECT_EQ(SceneToJson(back), text);
  ASSERT_EQ(back.printed_sheets.size(), 2u);
  EXPECT_EQ(back.printed_sheets[0].yaw_deg, 1.0 / 3.0);
  ASSERT_EQ(back.printed_sheets[0].circles.size(), 2u);
  EXPECT_EQ(back.printed_sheets[0].circles[1].radius_mm, 19.8);
  ASSERT_TRUE(back.printed_sheets[1].world_from_sheet.has_value());
  EXPECT_EQ(back.printed_sheets[1].world_from_sheet->matrix(), pose.matrix());
  EXPECT_EQ(WorldFromSheet(back.printed_sheets[1]).matrix(), pose.matrix());
  EXPECT_NEAR(WorldFromSheet(back.printed_sheets[0]).translation().z(), 0.1, 1e-15);

  EXPECT_THAT(ErrorOf(R"({"printed_sheets": [{"circles": [{"radius": 3}]}]})"),
              HasSubstr("bad.json: /printed_sheets/0/circles/0/radius: unknown key 'radius'"));
  EXPECT_THAT(ErrorOf(R"({"printed_sheets": [{"circles": [{"radius_mm": -3}]}]})"),
              HasSubstr("printed_sheets[0].circles[0].radius_mm must be positive"));
  EXPECT_THAT(ErrorOf(R"({"printed_sheets": [{"circles": [{"centre_mm": [140, 0]}]}]})"),
              HasSubstr("printed_sheets[0].circles[0] must lie on the sheet"));
  EXPECT_THAT(ErrorOf(R"({"printed_sheets": [{"ink_material": "ink"}]})"),
              HasSubstr("printed_sheets[0].ink_material"));
  EXPECT_THAT(ErrorOf(R"({"printed_sheets": [{"yaw_deg": 3, "world_from_sheet": )" +
                      std::string(R"({"R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "t": [0, 0, 0]}}]})")),
              HasSubstr("give either 'world_from_sheet' or 'xy_mm'/'yaw_deg'"));
  // A scene without sheets writes no "printed_sheets" key (older scene files keep their bytes).
  EXPECT_THAT(SceneToJson(DefaultScene()), ::testing::Not(HasSubstr("printed_sheets")));
}

// The mesh a scene file names is the one beside it, whatever the current directory.
TEST(ReadSceneFile, MakesRelativeMeshFilesAbsoluteAgainstTheFilesFolder) {
  const palletlab::testing::TempFolder temp("scene_json_mesh");
  const std::filesystem::path file = temp.Path() / "sub" / "scene.json";
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << R"({"parts": [{"mesh_file": "../meshes/brick.ply"},
                                       {"mesh_file": "/abs/brick.ply"},
                                       {"part": "pin"}]})";
  const Scene scene = ReadSceneFile(file);
  ASSERT_EQ(scene.parts.size(), 3U);
  EXPECT_EQ(scene.parts[0].mesh_file,
            (std::filesystem::absolute(temp.Path()) / "meshes" / "brick.ply").string());
  EXPECT_EQ(scene.parts[1].mesh_file, "/abs/brick.ply");
  EXPECT_EQ(scene.parts[2].mesh_file, "");
  EXPECT_EQ(scene.parts[2].part, "pin");
}

TEST(ReadSceneFile, MissingFileIsNamed) {
  try {
    ReadSceneFile("/nonexistent/scene.json");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scene.json: cannot open"));
  }
}

}  // namespace
}  // namespace palletlab::scenes
