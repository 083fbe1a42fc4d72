// `palletlab run`, the main job, on a small budget.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "tests/testing/run_command.h"

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;
using testing::RunPalletlab;

TEST(RunCommand, RunsEveryBuiltStageAndWritesItsFiles) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "palletlab_run_test";
  std::filesystem::remove_all(out);
  const auto result = RunPalletlab("run --out " + out.string() + " --render-frames 1 --spp 1");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("224 frames of thesis_protocol"));
  EXPECT_THAT(result.out, HasSubstr("all valid"));
  EXPECT_THAT(result.out, HasSubstr("not built yet"));
  EXPECT_TRUE(std::filesystem::exists(out / "models" / "models_info.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "scenes" / "000223.json"));
  const std::filesystem::path frame = out / "dataset" / "test" / "000000";
  EXPECT_TRUE(std::filesystem::exists(out / "dataset" / "calibration.yml"));
  EXPECT_TRUE(std::filesystem::exists(frame / "scene_gt_left.json"));
  EXPECT_TRUE(std::filesystem::exists(frame / "features_right.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "preview" / "000000_pair.png"));
  const cv::Mat left =
      cv::imread((frame / "gray_left" / "000000.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty());
  EXPECT_EQ(left.cols, 512);
  // The pallet is lit: the image is neither black nor saturated on average.
  EXPECT_GT(cv::mean(left)[0], 40.0);
  EXPECT_LT(cv::mean(left)[0], 200.0);
  EXPECT_TRUE(std::filesystem::exists(out / "primitives" / "000000_right.png"));

  // A second run reuses the finished frame instead of rendering it again.
  const auto again = RunPalletlab("run --out " + out.string() + " --render-frames 1 --spp 1");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("0 rendered now, 1 already there"));
  std::filesystem::remove_all(out);
}

TEST(RunCommand, UnknownSpecIsAnError) {
  const auto result = RunPalletlab("run --out /tmp/palletlab_run_test_bad --spec no_such_spec");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("palletlab run: "));
  EXPECT_THAT(result.err, HasSubstr("no_such_spec"));
}

}  // namespace
}  // namespace palletlab::tools
