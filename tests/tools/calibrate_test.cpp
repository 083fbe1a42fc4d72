// `palletlab calibrate` as a user runs it: a small LED calibration (2^3 and 3^3 cubes, few
// evaluation points, no chessboard) with --out, read back through scenes/calibration_file.h.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "scenes/calibration_file.h"
#include "scenes/default_rig.h"
#include "tests/testing/eigen_matchers.h"
#include "tests/testing/run_command.h"

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;
using testing::RunPalletlab;

TEST(CalibrateCommand, SmallLedCalibrationPrintsTheTablesAndWritesACalibrationFile) {
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / "palletlab_calibrate_test";
  std::filesystem::remove_all(out);
  const auto result = RunPalletlab(
      "calibrate --cube-sizes 2 3 --eval-points 10 --chessboard-views 0 --led-spp 4 --out " +
      out.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("Table 4-4"));
  EXPECT_THAT(result.out, HasSubstr("0.61/0.61"));  // the thesis's 2^3 row beside ours
  EXPECT_THAT(result.out, HasSubstr("0.42/0.49"));
  EXPECT_THAT(result.out, HasSubstr("DLT+LM"));
  EXPECT_THAT(result.err, HasSubstr("3x3x3 cube"));  // progress on stderr
  ASSERT_TRUE(std::filesystem::exists(out / "summary.json"));
  std::ifstream summary_file(out / "summary.json");
  std::stringstream summary;
  summary << summary_file.rdbuf();
  EXPECT_THAT(summary.str(), HasSubstr("\"mean_reprojection_left_px\""));

  // The calibrated pair (3^3 cube with the robot's 0.1 mm error) is within a few tenths of a pixel
  // and a few tenths of a millimetre of the simulator's rig.
  const scenes::StereoCalibration calibration =
      scenes::ReadCalibrationFile(out / "calibration.yml");
  const scenes::StereoRig truth = scenes::DefaultRig();
  EXPECT_NEAR(calibration.rig.left.intrinsics.fx,
              truth.left.intrinsics.fx,
              0.01 * truth.left.intrinsics.fx);
  EXPECT_NEAR(calibration.rig.right.intrinsics.cy, truth.right.intrinsics.cy, 5.0);
  EXPECT_LT(
      (calibration.rig.left.world_from_cam.translation() - truth.left.world_from_cam.translation())
          .norm(),
      5.0);
  const Eigen::Vector3d probe(20, -30, 60);
  for (const auto& [calibrated, true_camera] :
       {std::pair{&calibration.rig.left, &truth.left}, {&calibration.rig.right, &truth.right}}) {
    EXPECT_LT((*scenes::Project(*calibrated, probe) - *scenes::Project(*true_camera, probe)).norm(),
              0.5);
  }
  std::filesystem::remove_all(out);
}

TEST(CalibrateCommand, HelpAndBadOptions) {
  const auto help = RunPalletlab("calibrate --help");
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_THAT(help.out, HasSubstr("--robot-error"));
  EXPECT_THAT(help.out, HasSubstr("--chessboard-views"));
  const auto bad = RunPalletlab("calibrate --cube-sizes 1 --chessboard-views 0");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("--cube-sizes"));
  const auto outside =
      RunPalletlab("calibrate --cube-sizes 2 --cube-side 2000 --chessboard-views 0");
  EXPECT_NE(outside.exit_code, 0);
  EXPECT_THAT(outside.err, HasSubstr("outside"));
  // Before any work: a --write-n whose cube is not calibrated would leave --out without the file.
  const auto unwritten =
      RunPalletlab("calibrate --cube-sizes 2 3 --write-n 7 --chessboard-views 0 --out x");
  EXPECT_NE(unwritten.exit_code, 0);
  EXPECT_THAT(unwritten.err, HasSubstr("--write-n 7: not one of --cube-sizes 2 3"));
}

}  // namespace
}  // namespace palletlab::tools
