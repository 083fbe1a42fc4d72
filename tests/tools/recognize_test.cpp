// `palletlab recognize` on a one-frame dataset, with observations from the ground truth and from
// stereo on the images.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "scenes/bop_results.h"
#include "tests/testing/run_command.h"

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;
using testing::RunPalletlab;

class RecognizeCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::filesystem::remove_all(Folder());
    // Frame 0 of the thesis protocol (the small block) at 4 samples per pixel (adaptive sampling
    // adds more on the metal), which stereo recognises (RunsOnADatasetWithoutGroundTruth).
    const auto made =
        RunPalletlab("dataset thesis_protocol --frames 0:1 --spp 4 --threads 1 --out " +
                     (Folder() / "dataset").string());
    ASSERT_EQ(made.exit_code, 0) << made.err;
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(Folder()); }
  static std::filesystem::path Folder() {
    return std::filesystem::temp_directory_path() / "palletlab_recognize_test";
  }
};

TEST_F(RecognizeCommand, FindsThePartFromTruthObservations) {
  const std::filesystem::path csv = Folder() / "results.csv";
  const auto result = RunPalletlab("recognize --dataset " + (Folder() / "dataset").string() +
                                   " --observations truth --noise-mm 0.5 --out " + csv.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("correct 1 (100.0 %), incorrect 0"));
  const std::vector<scenes::BopResult> results = scenes::ReadResultsCsv(csv);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results.front().obj_id, 1);  // small_block
  EXPECT_GT(results.front().time_s, 0.0);
  EXPECT_TRUE(std::filesystem::exists(Folder() / "results.json"));
}

TEST_F(RecognizeCommand, StereoSourceRunsTheWholePipelineOnTheImages) {
  const std::filesystem::path csv = Folder() / "stereo.csv";
  const auto result = RunPalletlab("recognize --dataset " + (Folder() / "dataset").string() +
                                   " --observations stereo --out " + csv.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  // The run must be complete (RunsOnADatasetWithoutGroundTruth checks what it finds).
  EXPECT_THAT(result.out, HasSubstr("palletlab recognize: 1 images"));
  EXPECT_NO_THROW(scenes::ReadResultsCsv(csv));
  EXPECT_TRUE(std::filesystem::exists(Folder() / "stereo.json"));
}

// The issue asks for any dataset with images and calibration: the same frame with its ground
// truth (poses, features, masks, depth) taken away gives the same poses, and no §6.1 counts.
TEST_F(RecognizeCommand, RunsOnADatasetWithoutGroundTruth) {
  const std::filesystem::path bare = Folder() / "bare";
  std::filesystem::remove_all(bare);
  std::filesystem::copy(Folder() / "dataset", bare, std::filesystem::copy_options::recursive);
  const std::filesystem::path scene = bare / "test/000000";
  for (const std::filesystem::directory_entry& entry : std::filesystem::directory_iterator(scene)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("scene_gt", 0) == 0 || name.rfind("features", 0) == 0 ||
        name.rfind("mask", 0) == 0 || name.rfind("depth", 0) == 0) {
      std::filesystem::remove_all(entry.path());
    }
  }
  const auto with_truth = RunPalletlab("recognize --dataset " + (Folder() / "dataset").string() +
                                       " --out " + (Folder() / "with_truth.csv").string());
  ASSERT_EQ(with_truth.exit_code, 0) << with_truth.err;
  const auto without = RunPalletlab("recognize --dataset " + bare.string() + " --out " +
                                    (Folder() / "without_truth.csv").string());
  ASSERT_EQ(without.exit_code, 0) << without.err;
  EXPECT_THAT(without.out, HasSubstr("palletlab recognize: 1 images"));
  EXPECT_THAT(without.out, ::testing::Not(HasSubstr("correct")));
  const std::vector<scenes::BopResult> a = scenes::ReadResultsCsv(Folder() / "with_truth.csv");
  const std::vector<scenes::BopResult> b = scenes::ReadResultsCsv(Folder() / "without_truth.csv");
  ASSERT_EQ(a.size(), 1u);  // the small block
  ASSERT_EQ(b.size(), a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].obj_id, b[i].obj_id);
    EXPECT_TRUE(a[i].cam_t_m2c_mm.isApprox(b[i].cam_t_m2c_mm, 1e-12));
  }
  // Scoring it is refused, with the reason.
  const auto score = RunPalletlab("score --dataset " + bare.string() + " --results " +
                                  (Folder() / "without_truth.csv").string() + " --out " +
                                  (Folder() / "score_bare").string());
  EXPECT_NE(score.exit_code, 0);
  EXPECT_THAT(score.err, HasSubstr("no ground truth"));
}

TEST_F(RecognizeCommand, SingleLimbHypothesesAreOnByDefaultAndNoSingleLimbSwitchesThemOff) {
  const auto summary_of = [](const std::string& flags) {
    const std::filesystem::path csv = Folder() / "single_limb.csv";
    const auto result = RunPalletlab("recognize --dataset " + (Folder() / "dataset").string() +
                                     " --observations truth " + flags + " --out " + csv.string());
    EXPECT_EQ(result.exit_code, 0) << result.err;
    std::ifstream file(Folder() / "single_limb.json");
    return nlohmann::json::parse(file)["summary"];
  };
  EXPECT_EQ(summary_of("")["single_limb"], true);
  EXPECT_EQ(summary_of("--single-limb")["single_limb"], true);
  EXPECT_EQ(summary_of("--no-single-limb")["single_limb"], false);
  EXPECT_EQ(summary_of("--thesis-only")["single_limb"], false);
}

TEST_F(RecognizeCommand, MissingCalibrationFileIsNamed) {
  const auto result = RunPalletlab("recognize --dataset " + (Folder() / "dataset").string() +
                                   " --calibration /nonexistent/calibration.yml --out " +
                                   (Folder() / "none.csv").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("/nonexistent/calibration.yml"));
}

TEST_F(RecognizeCommand, RefusesToWriteTheDetailsOverTheResults) {
  const std::string dataset = (Folder() / "dataset").string();
  const std::filesystem::path csv = Folder() / "kept.csv";
  const auto kept = RunPalletlab("recognize --dataset " + dataset + " --observations truth --out " +
                                 csv.string());
  ASSERT_EQ(kept.exit_code, 0) << kept.err;
  const auto same = RunPalletlab("recognize --dataset " + dataset + " --observations truth --out " +
                                 csv.string() + " --details " + csv.string());
  EXPECT_EQ(same.exit_code, 1);
  EXPECT_THAT(same.err, HasSubstr("is the results CSV (--out)"));
  EXPECT_EQ(scenes::ReadResultsCsv(csv).size(), 1u);  // still the results of the first run
  const auto json_out =
      RunPalletlab("recognize --dataset " + dataset + " --observations truth --out " +
                   (Folder() / "results.json").string());
  EXPECT_EQ(json_out.exit_code, 1);
  EXPECT_THAT(json_out.err, HasSubstr("the details JSON would take the same name"));
}

TEST_F(RecognizeCommand, MissingDatasetIsAnError) {
  const auto result = RunPalletlab("recognize --dataset /nonexistent/palletlab --out " +
                                   (Folder() / "none.csv").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("palletlab recognize: "));
}

}  // namespace
}  // namespace palletlab::tools
