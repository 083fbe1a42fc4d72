// `palletlab scene` as a user runs it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/testing/run_command.h"
#include "tests/testing/temp_folder.h"

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;
using testing::RunPalletlab;

// Scene files written by the tests, removed at exit.
std::filesystem::path WriteTemp(const std::string& name, const std::string& text) {
  static const testing::TempFolder folder("scene_command");
  return folder.Write(name, text);
}

TEST(SceneCommand, ThesisProtocolExpandsToAbout200FramesWithCountsPerPart) {
  const auto result = RunPalletlab("scene thesis_protocol");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("224 frames"));
  EXPECT_THAT(result.out, HasSubstr("small_block              3     24"));
  EXPECT_THAT(result.out, HasSubstr("valid: all 224 frames"));
}

TEST(SceneCommand, ListsFramesAndSummarisesOne) {
  const auto list = RunPalletlab("scene thesis_protocol --list --no-validate");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_THAT(list.out, HasSubstr("   223 generator=thesis_protocol"));
  const auto frame = RunPalletlab("scene random_pallet --frame 2");
  ASSERT_EQ(frame.exit_code, 0) << frame.err;
  EXPECT_THAT(frame.out, HasSubstr("baseline 120.0 mm"));
  EXPECT_THAT(frame.out, HasSubstr("650.0 mm from the pallet centre"));
  EXPECT_THAT(frame.out, HasSubstr(" px, right "));
  EXPECT_THAT(frame.out, HasSubstr("valid: no problems"));
}

TEST(SceneCommand, ValidSceneFilePassesAndIntersectingPartsFail) {
  const auto good = RunPalletlab(
      "scene " +
      WriteTemp(
          "palletlab_scene_test_good.json",
          R"({"parts": [{"part": "pin", "xy_mm": [-60, 0]}, {"part": "l_bracket", "xy_mm": [40, 0]}]})")
          .string());
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_THAT(good.out, HasSubstr("valid: no problems"));

  const auto bad = RunPalletlab(
      "scene " +
      WriteTemp("palletlab_scene_test_bad.json",
                R"({"parts": [{"part": "pin"}, {"part": "l_bracket", "xy_mm": [5, 0]}]})")
          .string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("palletlab scene: 1 problem:"));
  EXPECT_THAT(bad.err, HasSubstr("parts[1]: intersects parts[0]"));
}

TEST(SceneCommand, TyposAndUnknownNamesAreClearErrors) {
  const auto typo = RunPalletlab("scene " + WriteTemp("palletlab_scene_test_typo.json",
                                                      R"({"parts": [{"part": "pin", "yaw": 3}]})")
                                                .string());
  EXPECT_EQ(typo.exit_code, 1);
  EXPECT_THAT(typo.err, HasSubstr("/parts/0/yaw: unknown key 'yaw'"));
  const auto unknown = RunPalletlab("scene no_such_spec");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err,
              HasSubstr("'no_such_spec' is neither a file nor a built-in dataset spec"));
  const auto range = RunPalletlab("scene thesis_protocol --frame 999");
  EXPECT_EQ(range.exit_code, 1);
  EXPECT_THAT(range.err, HasSubstr("--frame 999 is out of range (the spec has 224 frames)"));
}

// Options that select among a spec's frames do nothing for a scene file, and scene files are
// written only into an empty folder.
TEST(SceneCommand, SpecOptionsOnASceneFileAndAFullScenesFolderAreRefused) {
  const std::string scene =
      WriteTemp("palletlab_scene_test_one.json", R"({"parts": [{"part": "pin"}]})").string();
  for (const std::string& option : {std::string("--frame 3"),
                                    std::string("--list"),
                                    std::string("--write-scenes /tmp/palletlab_scene_unused")}) {
    const auto refused = RunPalletlab("scene " + scene + " " + option);
    EXPECT_EQ(refused.exit_code, 1) << option;
    EXPECT_THAT(refused.err, HasSubstr("a scene file, not a dataset spec")) << option;
  }
  const testing::TempFolder full("scene_full");
  full.Write("000999.json", "{}");
  const auto into_full =
      RunPalletlab("scene thesis_protocol --no-validate --write-scenes " + full.Path().string());
  EXPECT_EQ(into_full.exit_code, 1);
  EXPECT_THAT(into_full.err, HasSubstr("is not an empty folder"));
}

}  // namespace
}  // namespace palletlab::tools
