// `palletlab stereo` as a user runs it, on a one-frame thesis-protocol dataset rendered by the
// test (256 × 256 px, two samples per pixel).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "scenes/dataset_spec.h"
#include "scenes/default_rig.h"
#include "tests/scenes/dataset_fixtures.h"
#include "tests/testing/run_command.h"

namespace palletlab::tools {
namespace {

using scenes::testing::TempFolder;
using ::testing::HasSubstr;
using testing::RunPalletlab;

std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// One frame of the thesis protocol with a small rig; rendered once for all tests.
class StereoCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new TempFolder("stereo_cmd");
    scenes::DatasetSpec spec = scenes::BuiltInDatasetSpec("thesis_protocol");
    scenes::DefaultRigOptions rig;
    rig.width_px = 256;
    rig.height_px = 256;
    spec.base.rig = scenes::DefaultRig(rig);
    const std::filesystem::path file = folder_->Path() / "spec.json";
    std::ofstream(file) << scenes::DatasetSpecToJson(spec);
    const auto result = RunPalletlab("dataset " + file.string() + " --out " + Dataset().string() +
                                     " --frames 0:1 --spp 2 --threads 2");
    ASSERT_EQ(result.exit_code, 0) << result.err;
  }
  static void TearDownTestSuite() {
    delete folder_;
    folder_ = nullptr;
  }
  static std::filesystem::path Dataset() { return folder_->Path() / "dataset"; }
  static TempFolder* folder_;
};

TempFolder* StereoCommand::folder_ = nullptr;

TEST_F(StereoCommand, WritesTheWireframeAndTheScores) {
  const std::filesystem::path out = folder_->Path() / "out";
  const auto result =
      RunPalletlab("stereo --dataset " + Dataset().string() + " --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("1 pairs"));
  EXPECT_THAT(result.out, HasSubstr("end-point distance to the nearest visible model edge"));
  EXPECT_THAT(result.out, HasSubstr("time per pair"));
  const std::string frame = ReadText(out / "stereo_000000.json");
  EXPECT_THAT(frame, HasSubstr("\"vertices_mm\""));
  EXPECT_THAT(frame, HasSubstr("\"edges\""));
  EXPECT_THAT(frame, HasSubstr("\"circles\""));
  EXPECT_THAT(ReadText(out / "stereo_summary.json"), HasSubstr("\"pairs\": 1"));
}

TEST_F(StereoCommand, TruthPrimitivesReconstructExactly) {
  // The ground-truth visible features as the 2-D input: every line that lands on a model edge
  // does so to rounding (the dataset has no lens distortion), and the median end point is exact.
  for (const char* method : {"thesis", "closed-form"}) {
    const auto result = RunPalletlab("stereo --dataset " + Dataset().string() +
                                     " --input truth --circle-method " + method);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    std::smatch all;
    ASSERT_TRUE(std::regex_search(
        result.out, all, std::regex(R"(\n\s+all\s+(\d+)\s+([0-9.]+)\s+([0-9.]+))")))
        << result.out;
    EXPECT_GT(std::stoi(all[1]), 0) << result.out;
    EXPECT_LT(std::stod(all[2]), 0.001) << result.out;  // median end-point error, mm
    std::smatch recall;
    ASSERT_TRUE(std::regex_search(result.out, recall, std::regex(R"(recall (\d+)/(\d+) visible)")));
    EXPECT_GT(std::stoi(recall[1]), 0) << result.out;
  }
}

TEST_F(StereoCommand, CalibrationFileAndFrameRange) {
  const auto own = RunPalletlab("stereo --dataset " + Dataset().string() + " --calibration " +
                                (Dataset() / "calibration.yml").string() + " --frames 0:1");
  ASSERT_EQ(own.exit_code, 0) << own.err;
  EXPECT_THAT(own.out, HasSubstr("calibration.yml"));
  const auto none = RunPalletlab("stereo --dataset " + Dataset().string() + " --frames 5:9");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_THAT(none.err, HasSubstr("no frames"));
}

TEST_F(StereoCommand, PrecisionOverNoiseRenders) {
  // Three renders with independent sensor noise: the first reproduces the dataset's images (the
  // radiance is traced again, the sensor applied with the frame's own seed), and the table and
  // the summary's "precision" section report the spread.
  const std::filesystem::path out = folder_->Path() / "precision";
  const auto result = RunPalletlab("stereo --dataset " + Dataset().string() +
                                   " --precision-renders 3 --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("precision over 3 renders"));
  EXPECT_THAT(result.out, HasSubstr("1/1 first renders identical to the dataset's images"));
  EXPECT_THAT(result.out, HasSubstr("15–45"));
  const std::string summary = ReadText(out / "stereo_summary.json");
  EXPECT_THAT(summary, HasSubstr("\"precision\""));
  EXPECT_THAT(summary, HasSubstr("\"lines_by_epipolar_angle\""));
  const auto truth = RunPalletlab("stereo --dataset " + Dataset().string() +
                                  " --input truth --precision-renders 3");
  EXPECT_EQ(truth.exit_code, 1);
  EXPECT_THAT(truth.err, HasSubstr("--precision-renders needs --input detected"));
}

TEST(StereoCommandArguments, HelpAndBadArguments) {
  const auto help = RunPalletlab("stereo --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option :
       {"--dataset", "--calibration", "--frames", "--out", "--circle-method"}) {
    EXPECT_THAT(help.out, HasSubstr(option));
  }
  EXPECT_EQ(RunPalletlab("stereo --dataset x --circle-method nonsense").exit_code, 2);
  const auto missing = RunPalletlab("stereo --dataset /nonexistent/dataset");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("palletlab stereo:"));
}

}  // namespace
}  // namespace palletlab::tools
