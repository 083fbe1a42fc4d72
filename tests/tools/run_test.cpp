// `palletlab run`, the main job, on a small budget.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "cad/file_io.h"
#include "tests/testing/run_command.h"
#include "tests/testing/temp_folder.h"

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunPalletlab;

TEST(RunCommand, RunsTheWholeLoopAndWritesTheReport) {
  const testing::TempFolder temp("run_command");
  const std::filesystem::path out = temp.Path() / "out";
  const std::string command = "run --out " + out.string() + " --frames 0:1 --spp 1";
  const auto result = RunPalletlab(command);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("56 frames of thesis_protocol_quick"));
  EXPECT_THAT(result.out, HasSubstr("all valid"));
  EXPECT_THAT(result.out, HasSubstr("palletlab run: 1 stereo pairs, 1 parts to find"));
  EXPECT_THAT(result.out, HasSubstr("identity (thesis §6.1)  correct "));
  EXPECT_THAT(result.out, HasSubstr("report.html"));
  EXPECT_TRUE(std::filesystem::exists(out / "scenes" / "000055.json"));
  const std::filesystem::path frame = out / "dataset" / "test" / "000000";
  EXPECT_TRUE(std::filesystem::exists(out / "dataset" / "models" / "models_info.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "dataset" / "calibration.yml"));
  EXPECT_TRUE(std::filesystem::exists(frame / "scene_gt_left.json"));
  EXPECT_TRUE(std::filesystem::exists(frame / "features_right.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "preview" / "000000_pair.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "primitives" / "000000_right.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "results.csv"));
  EXPECT_TRUE(std::filesystem::exists(out / "report" / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "report" / "report.html"));
  const cv::Mat left =
      cv::imread((frame / "gray_left" / "000000.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty());
  EXPECT_EQ(left.cols, 512);
  // The pallet is lit: the image is neither black nor saturated on average.
  EXPECT_GT(cv::mean(left)[0], 40.0);
  EXPECT_LT(cv::mean(left)[0], 200.0);

  // A second run reuses the finished frame instead of rendering it again.
  const auto again = RunPalletlab(command);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("0 rendered now, 1 already there"));

  // Another spec into the same folder is refused, and the scene files stay those of the dataset.
  const std::string scene_before = cad::ReadFileCapped(out / "scenes" / "000000.json", 1 << 24);
  const auto other =
      RunPalletlab("run --out " + out.string() + " --spec random_pallet --frames 0:1 --spp 1");
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_THAT(other.err, HasSubstr("refusing to resume into it"));
  EXPECT_EQ(cad::ReadFileCapped(out / "scenes" / "000000.json", 1 << 24), scene_before);
  EXPECT_TRUE(std::filesystem::exists(out / "scenes" / "000055.json"));
}

TEST(RunCommand, ExistingDatasetIsRecognisedWithoutRendering) {
  const testing::TempFolder temp("run_command_dataset");
  const auto made = RunPalletlab("dataset thesis_protocol --frames 0:1 --spp 1 --threads 1 --out " +
                                 (temp.Path() / "dataset").string());
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto result = RunPalletlab("run --dataset " + (temp.Path() / "dataset").string() +
                                   " --observations truth --out " + (temp.Path() / "out").string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, Not(HasSubstr("render ")));
  // The matcher alone on the ground-truth wireframe finds the small block.
  EXPECT_THAT(result.out, HasSubstr("correct 1 (100.0 %)"));
  EXPECT_TRUE(std::filesystem::exists(temp.Path() / "out" / "report" / "report.html"));
  // Nothing is rendered, so a renderer option is refused rather than ignored.
  const auto spp = RunPalletlab("run --dataset " + (temp.Path() / "dataset").string() +
                                " --spp 3 --out " + (temp.Path() / "out2").string());
  EXPECT_EQ(spp.exit_code, 2);  // a command-line error
  EXPECT_THAT(spp.err,
              ::testing::AllOf(HasSubstr("excludes"), HasSubstr("--spp"), HasSubstr("--dataset")));
  EXPECT_FALSE(std::filesystem::exists(temp.Path() / "out2"));
}

TEST(RunCommand, UnknownSpecIsAnErrorAndLeavesNoFolder) {
  const testing::TempFolder temp("run_command_bad_spec");
  const std::filesystem::path out = temp.Path() / "out";
  const auto result = RunPalletlab("run --out " + out.string() + " --spec no_such_spec");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("palletlab run: "));
  EXPECT_THAT(result.err, HasSubstr("no_such_spec"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace palletlab::tools
