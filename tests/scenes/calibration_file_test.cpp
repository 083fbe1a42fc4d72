#include "scenes/calibration_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "scenes/default_rig.h"
#include "tests/scenes/dataset_fixtures.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::scenes {
namespace {

using ::testing::HasSubstr;

StereoRig DistortedRig() {
  StereoRig rig = DefaultRig();
  rig.left.distortion = {-0.1, 0.01, 1e-4, -2e-4, 1.0 / 3.0 * 1e-3};
  rig.right.intrinsics.fx += 0.125;
  return rig;
}

Eigen::MatrixXd Read(const cv::FileStorage& storage, const std::string& key) {
  cv::Mat mat;
  storage[key] >> mat;
  Eigen::MatrixXd matrix;
  cv::cv2eigen(mat, matrix);
  return matrix;
}

TEST(CalibrationFile, OpenCvFileStorageReadsEveryValueExactly) {
  const StereoRig rig = DistortedRig();
  const testing::TempFolder folder("calibration_opencv");
  const std::filesystem::path file = folder.Path() / "calibration.yml";
  WriteCalibrationFile(rig, file);
  cv::FileStorage storage(file.string(), cv::FileStorage::READ);
  ASSERT_TRUE(storage.isOpened());
  const Rectification rect = StereoRectification(rig);
  const Eigen::Isometry3d right_from_left = RightFromLeft(rig);
  EXPECT_EQ(static_cast<int>(storage["image_width"]), rig.left.width_px);
  EXPECT_EQ(static_cast<int>(storage["image_height"]), rig.left.height_px);
  // Doubles are written with 17 significant digits, so the tolerance is 0.
  EXPECT_EQ(Read(storage, "K1"), CameraMatrix(rig.left.intrinsics));
  EXPECT_EQ(Read(storage, "K2"), CameraMatrix(rig.right.intrinsics));
  Eigen::MatrixXd d1(1, 5);
  d1 << -0.1, 0.01, 1e-4, -2e-4, 1.0 / 3.0 * 1e-3;
  EXPECT_EQ(Read(storage, "D1"), d1);
  EXPECT_EQ(Read(storage, "R"), Eigen::MatrixXd(right_from_left.linear()));
  EXPECT_EQ(Read(storage, "T"), Eigen::MatrixXd(right_from_left.translation()));
  EXPECT_EQ(Read(storage, "R1"), Eigen::MatrixXd(rect.R1));
  EXPECT_EQ(Read(storage, "P2"), Eigen::MatrixXd(rect.P2));
  EXPECT_EQ(Read(storage, "Q"), Eigen::MatrixXd(rect.Q));
  EXPECT_EQ(Read(storage, "P_left"), Eigen::MatrixXd(ProjectionMatrix(rig.left)));
  EXPECT_EQ(Read(storage, "world_from_right"), Eigen::MatrixXd(rig.right.world_from_cam.matrix()));
}

TEST(CalibrationFile, OurReaderGivesBackTheRigAndRectificationExactly) {
  const StereoRig rig = DistortedRig();
  const StereoCalibration read = CalibrationFromYaml(CalibrationToYaml(rig), "c.yml");
  EXPECT_EQ(read.rig.left.intrinsics.fx, rig.left.intrinsics.fx);
  EXPECT_EQ(read.rig.right.intrinsics.fx, rig.right.intrinsics.fx);
  EXPECT_EQ(read.rig.left.distortion.k3, rig.left.distortion.k3);
  EXPECT_EQ(read.rig.right.world_from_cam.matrix(), rig.right.world_from_cam.matrix());
  EXPECT_EQ(read.rig.left.width_px, rig.left.width_px);
  const Rectification rect = StereoRectification(rig);
  EXPECT_EQ(read.rectification.P1, rect.P1);
  EXPECT_EQ(read.rectification.Q, rect.Q);
  EXPECT_EQ(read.rectification.valid_roi_right_px, rect.valid_roi_right_px);
  EXPECT_EQ(read.rectification.width_px, rect.width_px);
}

TEST(CalibrationFile, MissingKeyAndWrongShapeNameTheFileAndKey) {
  const std::string yaml = CalibrationToYaml(DefaultRig());
  const auto message = [](const std::string& text) {
    try {
      CalibrationFromYaml(text, "c.yml");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  std::string missing = yaml;
  missing.replace(missing.find("\nD2:"), 4, "\nD9:");
  EXPECT_THAT(message(missing), HasSubstr("c.yml: D2: missing"));
  std::string shape = yaml;
  const size_t t_at = shape.find("\nT:");
  shape.replace(shape.find("rows: 3", t_at), 7, "rows: 1");
  shape.replace(shape.find("cols: 1", t_at), 7, "cols: 3");
  EXPECT_THAT(message(shape), HasSubstr("c.yml: T: expected a 3x1 matrix"));
  EXPECT_THAT(message("not: [yaml"), HasSubstr("c.yml"));
  // A key the file does not hold, e.g. a third camera's distortion, is not ignored.
  std::string extra = yaml;
  extra.replace(extra.find("\nD2:"), 4, "\nD3: [ 0.1 ]\nD2:");
  EXPECT_THAT(message(extra), HasSubstr("c.yml: D3: unknown key"));
}

TEST(CalibrationFile, RelativePoseInconsistentWithWorldPosesIsRefused) {
  StereoRig moved = DefaultRig();
  moved.right.world_from_cam.translation().x() += 1.0;
  std::string yaml = CalibrationToYaml(moved);
  // Splice the cameras' world poses of the unmoved rig into the moved rig's file.
  const std::string original = CalibrationToYaml(DefaultRig());
  const auto tail = [](const std::string& text) {
    return text.substr(text.find("world_from_left"));
  };
  yaml = yaml.substr(0, yaml.find("world_from_left")) + tail(original);
  EXPECT_THROW(
      {
        try {
          CalibrationFromYaml(yaml, "c.yml");
        } catch (const std::runtime_error& e) {
          EXPECT_THAT(e.what(), HasSubstr("c.yml: R, T"));
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
}  // namespace palletlab::scenes
