// calibration.yml of a dataset (DESIGN §3.2): the stereo calibration as OpenCV's cv::FileStorage
// YAML, so cv::FileStorage (and any OpenCV stereo tool) reads it directly. Keys: K1 D1 K2 D2 R T
// (OpenCV convention: X_right = R · X_left + T, mm), R1 R2 P1 P2 Q (cv::stereoRectify, see
// scenes/stereo_rig.h), roi1 roi2 (valid rectified regions x y w h), P_left P_right (3×4
// K [R | t], world → undistorted pixels; the thesis's camera matrices, §4.4.3), image_width,
// image_height, and world_from_left / world_from_right (4×4) so the world frame is recoverable.
#pragma once

#include <filesystem>
#include <ostream>
#include <string>

#include "scenes/stereo_rig.h"

namespace palletlab::scenes {

struct StereoCalibration {
  StereoRig rig;                // both cameras, with their world poses
  Rectification rectification;  // as StereoRectification(rig) computed it
};

// The YAML text; the rectification is computed with StereoRectification(rig, options).
std::string CalibrationToYaml(const StereoRig& rig, const RectificationOptions& options = {});

// Parses calibration YAML; `source` names it in errors. Throws std::runtime_error
// "<source>: <key>: reason" for a missing key, a matrix of the wrong size or type, a syntax
// error, or R, T inconsistent (beyond 1e-6) with world_from_left and world_from_right.
StereoCalibration CalibrationFromYaml(const std::string& text, const std::string& source);

// File forms; writing is atomic.
void WriteCalibrationFile(const StereoRig& rig,
                          const std::filesystem::path& file,
                          const RectificationOptions& options = {});
StereoCalibration ReadCalibrationFile(const std::filesystem::path& file);

std::ostream& operator<<(std::ostream& os, const StereoCalibration& calibration);

}  // namespace palletlab::scenes
