#include "scenes/calibration_file.h"

#include <algorithm>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>
#include <string>

#include "cad/file_io.h"

namespace palletlab::scenes {
namespace {

constexpr std::size_t kMaxCalibrationBytes = std::size_t{1} << 20;

// Every key of the file, in the order CalibrationToYaml writes them.
constexpr const char* kKeys[] = {"image_width",
                                 "image_height",
                                 "K1",
                                 "D1",
                                 "K2",
                                 "D2",
                                 "R",
                                 "T",
                                 "R1",
                                 "R2",
                                 "P1",
                                 "P2",
                                 "Q",
                                 "roi1",
                                 "roi2",
                                 "rectified_width",
                                 "rectified_height",
                                 "P_left",
                                 "P_right",
                                 "world_from_left",
                                 "world_from_right"};

cv::Mat ToMat(const Eigen::MatrixXd& matrix) {
  cv::Mat mat;
  cv::eigen2cv(matrix, mat);
  return mat;
}

Eigen::MatrixXd DistortionRow(const Distortion& d) {
  Eigen::MatrixXd row(1, 5);
  row << d.k1, d.k2, d.p1, d.p2, d.k3;
  return row;
}

Eigen::MatrixXd RoiRow(const Eigen::Vector4i& roi) { return roi.cast<double>().transpose(); }

[[noreturn]] void Fail(const std::string& source, const std::string& key, const std::string& why) {
  throw std::runtime_error(source + ": " + key + ": " + why);
}

// The matrix at `key`, which must be rows × cols of doubles.
Eigen::MatrixXd ReadMatrix(const cv::FileStorage& storage,
                           const std::string& source,
                           const std::string& key,
                           int rows,
                           int cols) {
  const cv::FileNode node = storage[key];
  if (node.empty() || node.isNone()) Fail(source, key, "missing");
  cv::Mat mat;
  try {
    node >> mat;
  } catch (const cv::Exception& e) {
    Fail(source, key, std::string("not an OpenCV matrix: ") + e.what());
  }
  if (mat.empty()) Fail(source, key, "not an OpenCV matrix (!!opencv-matrix)");
  if (mat.rows != rows || mat.cols != cols || mat.channels() != 1) {
    Fail(source,
         key,
         "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " +
             std::to_string(mat.rows) + "x" + std::to_string(mat.cols));
  }
  mat.convertTo(mat, CV_64F);
  Eigen::MatrixXd matrix;
  cv::cv2eigen(mat, matrix);
  if (!matrix.allFinite()) Fail(source, key, "contains a non-finite number");
  return matrix;
}

int ReadInt(const cv::FileStorage& storage, const std::string& source, const std::string& key) {
  const cv::FileNode node = storage[key];
  if (node.empty() || node.isNone()) Fail(source, key, "missing");
  if (!node.isInt()) Fail(source, key, "expected an integer");
  return static_cast<int>(node);
}

Eigen::Isometry3d ReadRigid(const cv::FileStorage& storage,
                            const std::string& source,
                            const std::string& key) {
  const Eigen::Matrix4d m = ReadMatrix(storage, source, key, 4, 4);
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  if ((rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      rotation.determinant() < 0 || m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    Fail(source, key, "not a rigid transform");
  }
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.linear() = rotation;
  transform.translation() = m.topRightCorner<3, 1>();
  return transform;
}

PinholeCamera ReadCamera(const cv::FileStorage& storage,
                         const std::string& source,
                         const std::string& k_key,
                         const std::string& d_key,
                         const std::string& pose_key,
                         int width_px,
                         int height_px) {
  PinholeCamera camera;
  camera.width_px = width_px;
  camera.height_px = height_px;
  const Eigen::Matrix3d k = ReadMatrix(storage, source, k_key, 3, 3);
  if (k(0, 1) != 0.0 || k(1, 0) != 0.0 || k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0) {
    Fail(source, k_key, "expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  camera.intrinsics = {k(0, 0), k(1, 1), k(0, 2), k(1, 2)};
  const Eigen::MatrixXd d = ReadMatrix(storage, source, d_key, 1, 5);
  camera.distortion = {d(0, 0), d(0, 1), d(0, 2), d(0, 3), d(0, 4)};
  camera.world_from_cam = ReadRigid(storage, source, pose_key);
  try {
    camera.Check();
  } catch (const std::invalid_argument& e) {
    Fail(source, k_key, e.what());
  }
  return camera;
}

}  // namespace

std::string CalibrationToYaml(const StereoRig& rig, const RectificationOptions& options) {
  rig.Check();
  const Rectification rect = StereoRectification(rig, options);
  const Eigen::Isometry3d right_from_left = RightFromLeft(rig);
  cv::FileStorage storage(
      ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  storage << "image_width" << rig.left.width_px;
  storage << "image_height" << rig.left.height_px;
  storage << "K1" << ToMat(CameraMatrix(rig.left.intrinsics));
  storage << "D1" << ToMat(DistortionRow(rig.left.distortion));
  storage << "K2" << ToMat(CameraMatrix(rig.right.intrinsics));
  storage << "D2" << ToMat(DistortionRow(rig.right.distortion));
  storage << "R" << ToMat(right_from_left.linear());
  storage << "T" << ToMat(right_from_left.translation());
  storage << "R1" << ToMat(rect.R1) << "R2" << ToMat(rect.R2);
  storage << "P1" << ToMat(rect.P1) << "P2" << ToMat(rect.P2) << "Q" << ToMat(rect.Q);
  storage << "roi1" << ToMat(RoiRow(rect.valid_roi_left_px));
  storage << "roi2" << ToMat(RoiRow(rect.valid_roi_right_px));
  storage << "rectified_width" << rect.width_px << "rectified_height" << rect.height_px;
  storage << "P_left" << ToMat(ProjectionMatrix(rig.left));
  storage << "P_right" << ToMat(ProjectionMatrix(rig.right));
  storage << "world_from_left" << ToMat(rig.left.world_from_cam.matrix());
  storage << "world_from_right" << ToMat(rig.right.world_from_cam.matrix());
  return storage.releaseAndGetString();
}

StereoCalibration CalibrationFromYaml(const std::string& text, const std::string& source) {
  cv::FileStorage storage;
  try {
    storage.open(text,
                 cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(source + ": not a valid OpenCV YAML file: " + e.what());
  }
  if (!storage.isOpened()) throw std::runtime_error(source + ": not a valid OpenCV YAML file");
  StereoCalibration calibration;
  const int width_px = ReadInt(storage, source, "image_width");
  const int height_px = ReadInt(storage, source, "image_height");
  calibration.rig.left =
      ReadCamera(storage, source, "K1", "D1", "world_from_left", width_px, height_px);
  calibration.rig.right =
      ReadCamera(storage, source, "K2", "D2", "world_from_right", width_px, height_px);
  const Eigen::Matrix3d r = ReadMatrix(storage, source, "R", 3, 3);
  const Eigen::Vector3d t = ReadMatrix(storage, source, "T", 3, 1);
  const Eigen::Isometry3d right_from_left = RightFromLeft(calibration.rig);
  if ((r - right_from_left.linear()).norm() > 1e-6 ||
      (t - right_from_left.translation()).norm() > 1e-6 * std::max(1.0, t.norm())) {
    Fail(source, "R, T", "disagree with world_from_left and world_from_right");
  }
  Rectification& rect = calibration.rectification;
  rect.R1 = ReadMatrix(storage, source, "R1", 3, 3);
  rect.R2 = ReadMatrix(storage, source, "R2", 3, 3);
  rect.P1 = ReadMatrix(storage, source, "P1", 3, 4);
  rect.P2 = ReadMatrix(storage, source, "P2", 3, 4);
  rect.Q = ReadMatrix(storage, source, "Q", 4, 4);
  rect.valid_roi_left_px = ReadMatrix(storage, source, "roi1", 1, 4).transpose().cast<int>();
  rect.valid_roi_right_px = ReadMatrix(storage, source, "roi2", 1, 4).transpose().cast<int>();
  rect.width_px = ReadInt(storage, source, "rectified_width");
  rect.height_px = ReadInt(storage, source, "rectified_height");
  // P_left and P_right are derived; check them so a hand-edited file cannot disagree silently.
  const std::pair<const char*, const PinholeCamera*> projections[] = {
      {"P_left", &calibration.rig.left}, {"P_right", &calibration.rig.right}};
  for (const auto& [key, camera] : projections) {
    const Eigen::MatrixXd p = ReadMatrix(storage, source, key, 3, 4);
    const Eigen::Matrix<double, 3, 4> expected = ProjectionMatrix(*camera);
    if ((p - expected).norm() > 1e-6 * expected.norm()) {
      Fail(source, key, "disagrees with K and world_from_cam");
    }
  }
  // Last, so that a misspelt key is reported as the key missing: anything else is unknown.
  for (const std::string& key : storage.root().keys()) {
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      Fail(source, key, "unknown key (this file holds only what CalibrationToYaml writes)");
    }
  }
  return calibration;
}

void WriteCalibrationFile(const StereoRig& rig,
                          const std::filesystem::path& file,
                          const RectificationOptions& options) {
  cad::WriteFileAtomically(file, CalibrationToYaml(rig, options));
}

StereoCalibration ReadCalibrationFile(const std::filesystem::path& file) {
  return CalibrationFromYaml(cad::ReadFileCapped(file, kMaxCalibrationBytes), file.string());
}

std::ostream& operator<<(std::ostream& os, const StereoCalibration& calibration) {
  return os << "StereoCalibration(" << calibration.rig << ", " << calibration.rectification << ")";
}

}  // namespace palletlab::scenes
