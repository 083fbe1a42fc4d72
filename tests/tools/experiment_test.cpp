// `palletlab experiment thesis` on a two-frame dataset with ground-truth observations: every
// section of experiment.json and experiment.html, the six points of the δ1 sweep, and the
// thesis's constants against the totals its text states.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cad/file_io.h"
#include "tests/testing/run_command.h"
#include "tools/experiment_report.h"

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;
using testing::RunPalletlab;

class ExperimentCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::filesystem::remove_all(Folder());
    // Frames 0 and 1 of the thesis protocol, one sample per pixel: only the truth is used.
    const auto made =
        RunPalletlab("dataset thesis_protocol --frames 0:2 --spp 1 --threads 1 --out " +
                     (Folder() / "dataset").string());
    ASSERT_EQ(made.exit_code, 0) << made.err;
    run_ = new testing::CommandOutput(RunPalletlab(
        "experiment thesis --dataset " + (Folder() / "dataset").string() +
        " --observations truth --noise-mm 0.5 --no-vsd --out " + (Folder() / "out").string()));
  }
  static void TearDownTestSuite() {
    delete run_;
    run_ = nullptr;
    std::filesystem::remove_all(Folder());
  }
  static std::filesystem::path Folder() {
    return std::filesystem::temp_directory_path() / "palletlab_experiment_test";
  }
  static nlohmann::json Json() {
    return nlohmann::json::parse(
        cad::ReadFileCapped(Folder() / "out" / "experiment.json", 64 << 20));
  }
  static testing::CommandOutput* run_;
};

testing::CommandOutput* ExperimentCommand::run_ = nullptr;

TEST_F(ExperimentCommand, PrintsTheTableAndTheReportPath) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  EXPECT_THAT(run_->out, HasSubstr("observe    2 pairs (truth)"));
  EXPECT_THAT(run_->out, HasSubstr("symmetries (Fig. 6-8)"));
  EXPECT_THAT(run_->out, HasSubstr("experiment.html"));
}

TEST_F(ExperimentCommand, JsonHasEverySweepAndTable) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const nlohmann::json e = Json();
  EXPECT_EQ(e["frames"], 2);
  EXPECT_EQ(e["observations"], "truth");
  ASSERT_EQ(e["reject_threshold_sweep"].size(), 6u);
  EXPECT_DOUBLE_EQ(e["reject_threshold_sweep"][0]["reject_threshold"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(e["reject_threshold_sweep"][5]["reject_threshold"].get<double>(), 0.2);
  ASSERT_EQ(e["scale_sweep"].size(), 5u);
  for (const nlohmann::json& point : e["reject_threshold_sweep"]) {
    EXPECT_EQ(point["targets"], 2);
    EXPECT_TRUE(point["mssd_mm_recall"].is_array());
    EXPECT_EQ(point["matching_s_per_pair"].size(), 2u);
  }
  // With the truth (σ 0.5 mm) the default finds both parts and places them within a few mm.
  EXPECT_EQ(e["default"]["correct"], 2);
  EXPECT_LT(e["default"]["median_translation_mm"].get<double>(), 5.0);
  EXPECT_FALSE(e["symmetries"]["on"]["symmetries"].get<bool>() ==
               e["symmetries"]["off"]["symmetries"].get<bool>());
  EXPECT_EQ(e["symmetries"]["cumulative_matching_s_off"].size(), 2u);
  EXPECT_TRUE(e["confusion"]["cells"].is_array());
  EXPECT_TRUE(e["timing"]["matching"].is_object());
  EXPECT_TRUE(e["thesis"]["table_6_3"].is_object());
  EXPECT_TRUE(std::filesystem::exists(Folder() / "out" / "default" / "report" / "report.html"));
}

TEST_F(ExperimentCommand, PageHasEverySection) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const std::string html = cad::ReadFileCapped(Folder() / "out" / "experiment.html", 64 << 20);
  for (const std::string& id : ExperimentSectionIds())
    EXPECT_THAT(html, HasSubstr("<section id='" + id + "'>")) << id;
  EXPECT_THAT(html, HasSubstr("<svg"));
  EXPECT_THAT(html, HasSubstr("thesis default"));
}

TEST(ThesisFigures, ReproduceTheTotalsOfSection631) {
  const nlohmann::json thesis = ThesisFiguresJson();
  int pairs = 0, correct = 0, reduced_correct = 0, reduced_no_detection_known = 0;
  for (const nlohmann::json& row : thesis["table_6_2"]) {
    const int part = row["part"].get<int>();
    const bool excluded = part == 7 || part == 16 || part == 18 || part == 24;
    pairs += row["pairs"].get<int>();
    correct += row["correct"].get<int>();
    if (!excluded) reduced_correct += row["correct"].get<int>();
    if (!excluded && row["no_detection"].is_number())
      reduced_no_detection_known += row["no_detection"].get<int>();
  }
  EXPECT_EQ(pairs, 200);
  EXPECT_EQ(correct, 99);
  EXPECT_EQ(reduced_correct, 93);
  EXPECT_LE(reduced_no_detection_known, 26);
}

TEST(ExperimentErrors, NeedsTheExperimentName) {
  const auto result = RunPalletlab("experiment");
  EXPECT_NE(result.exit_code, 0);
}

}  // namespace
}  // namespace palletlab::tools
