#include "scenes/dataset_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scenes/scene_generators.h"
#include "scenes/scene_json.h"
#include "tests/testing/temp_folder.h"

namespace palletlab::scenes {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::string& text, const std::string& source = "spec.json") {
  try {
    DatasetSpecFromJson(text, source);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DatasetSpec, JsonRoundTripIsExactForEveryBuiltIn) {
  for (const std::string& name : BuiltInDatasetSpecNames()) {
    DatasetSpec spec = BuiltInDatasetSpec(name);
    spec.seed = 18446744073709551615ull;
    spec.base.sensor.gain = 1.0 / 3.0;
    const std::string text = DatasetSpecToJson(spec);
    const DatasetSpec read = DatasetSpecFromJson(text, "<" + name + ">");
    EXPECT_EQ(DatasetSpecToJson(read), text) << name;
    EXPECT_EQ(read.seed, spec.seed);
    EXPECT_EQ(read.generator, spec.generator);
  }
}

TEST(DatasetSpec, QuickThesisProtocolHasEveryPositionTurnedTwice) {
  // 28 realistic stable positions of the 13 DIAC parts (thesis_protocol_test) × 2 yaws.
  EXPECT_EQ(FrameCount(BuiltInDatasetSpec("thesis_protocol_quick")), 56);
  EXPECT_EQ(FrameCount(BuiltInDatasetSpec("thesis_protocol")), 224);
}

TEST(DatasetSpec, MissingKeysKeepDefaults) {
  const DatasetSpec spec = DatasetSpecFromJson(R"({"generator": "random_pallet"})", "min.json");
  EXPECT_EQ(spec.random_pallet.frames, 20);
  EXPECT_EQ(spec.seed, 1u);
  EXPECT_EQ(SceneToJson(spec.base), SceneToJson(DefaultScene()));
  EXPECT_EQ(spec.random_pallet.parts.size(), 20u);
}

TEST(DatasetSpec, ErrorsNameTheFileAndPath) {
  EXPECT_THAT(ErrorOf(R"({"generator": "thesis"})"), HasSubstr("spec.json: /generator"));
  EXPECT_THAT(ErrorOf(R"({"generator": "thesis"})"), HasSubstr("random_pallet"));
  EXPECT_THAT(ErrorOf(R"({"generator": "sweep", "sweep": {"axis": "colour"}})"),
              HasSubstr("spec.json: /sweep/axis"));
  // Another generator's options would be ignored: an error, not a silent default.
  EXPECT_THAT(ErrorOf(R"({"generator": "random_pallet", "thesis_protocol": {"yaw_steps": 3}})"),
              HasSubstr("spec.json: /thesis_protocol: the options of generator 'thesis_protocol', "
                        "but the generator is 'random_pallet'"));
  EXPECT_THAT(ErrorOf(R"({"seeed": 3})"), HasSubstr("seeed"));
  EXPECT_THAT(ErrorOf(R"({"seeed": 3})"), HasSubstr("spec.json"));
  EXPECT_THAT(ErrorOf(R"({"thesis_protocol": {"yaw_step": 30}})"),
              HasSubstr("spec.json: /thesis_protocol"));
  EXPECT_THAT(ErrorOf(R"({"thesis_protocol": {"yaw_step": 30}})"), HasSubstr("yaw_step"));
  EXPECT_THAT(ErrorOf(R"({"random_pallet": {"parts": [{"part": "pin", "wieght": 2}]}})"),
              HasSubstr("spec.json: /random_pallet/parts/0"));
  EXPECT_THAT(ErrorOf(R"({"base": {"sensor": {"gian": 2}}})"),
              HasSubstr("spec.json: /base/sensor"));
  EXPECT_THAT(ErrorOf(R"({"sweep": {"rig": {"baseline": 2}}})"), HasSubstr("/sweep/rig"));
  EXPECT_THAT(ErrorOf(R"({"seed": "one"})"), HasSubstr("spec.json: /seed"));
  // Range errors of the generator in use name its block.
  EXPECT_THAT(ErrorOf(R"({"generator": "random_pallet", "random_pallet": {"min_parts": 0}})"),
              HasSubstr("spec.json: /random_pallet: need 1 <= min_parts"));
  // Margins and gaps that leave no room: every frame would be empty, yet valid.
  EXPECT_THAT(
      ErrorOf(R"({"generator": "random_pallet", "random_pallet": {"edge_margin_mm": 1e300}})"),
      HasSubstr("spec.json: /random_pallet: edge_margin_mm must leave room in region_mm"));
  EXPECT_THAT(ErrorOf(R"({"generator": "random_pallet", "random_pallet": {"min_gap_mm": 1e300}})"),
              HasSubstr("spec.json: /random_pallet: min_gap_mm must be smaller than region_mm"));
  EXPECT_THAT(ErrorOf(R"({"thesis_protocol": {"parts": ["pinn"]}})"), HasSubstr("pinn"));
  EXPECT_THAT(ErrorOf(R"({"generator": "sweep", "sweep": {"values": [1]}})"),
              HasSubstr("target_part"));
  EXPECT_THROW(BuiltInDatasetSpec("thesis"), std::invalid_argument);
}

TEST(DatasetSpec, SceneListReadsFilesRelativeToTheSpec) {
  const palletlab::testing::TempFolder temp("dataset_spec");
  const std::filesystem::path& dir = temp.Path();
  std::filesystem::create_directories(dir / "scenes");
  Scene scene = DefaultScene();
  PlacedPart part;
  part.part = "pin";
  part.xy_mm << 3, 4;
  scene.parts = {part};
  std::ofstream(dir / "scenes" / "a.json") << SceneToJson(scene);
  std::ofstream(dir / "spec.json")
      << R"({"generator": "scenes", "scenes": {"files": ["scenes/a.json", "scenes/a.json"]}})";
  const DatasetSpec spec = ReadDatasetSpecFile(dir / "spec.json");
  ASSERT_EQ(FrameCount(spec), 2);
  const GeneratedFrame frame = GenerateFrame(spec, 1);
  EXPECT_EQ(SceneToJson(frame.scene), SceneToJson(scene));
  EXPECT_EQ(frame.labels.at("scene_file"), "scenes/a.json");
  EXPECT_THROW(ReadDatasetSpecFile(dir / "missing.json"), std::runtime_error);
}

}  // namespace
}  // namespace palletlab::scenes
