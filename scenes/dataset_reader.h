// Reads a dataset in the layout of scenes/dataset_layout.h (DESIGN §3.2): dataset.json, the
// folder-level ground truth of every test/SSSSSS/ folder (read and checked when opening), and on
// request a frame's images and scene spec, the models and the calibration. Files are untrusted:
// every error names the file and, for JSON, the path inside it (DESIGN §6).
#pragma once

#include <filesystem>
#include <map>
#include <vector>

#include "cad/part.h"
#include "scenes/calibration_file.h"
#include "scenes/dataset_layout.h"
#include "scenes/image_png.h"
#include "scenes/model_files.h"

namespace palletlab::scenes {

class DatasetReader {
 public:
  // Reads dataset.json and the folder-level JSON files of every scene folder; a folder without
  // any ground-truth file (scene_gt, scene_gt_info, features, scene_gt_world) is read with no
  // instances in its frames (images and cameras only: what a recogniser needs). Throws
  // std::runtime_error naming the file (and JSON path) for a missing or malformed file, or when
  // the files of a folder disagree (an im_id missing from one, different instance counts).
  explicit DatasetReader(const std::filesystem::path& folder, const PngLimits& png_limits = {});

  const DatasetInfo& Info() const { return info_; }
  std::vector<int> FrameIds() const;  // increasing
  // Whether any scene folder has its ground-truth files (see the constructor).
  bool HasGroundTruth() const { return has_ground_truth_; }
  int SceneIdOf(int im_id) const;  // throws std::invalid_argument for an unknown im_id

  // The frame's ground truth with images, masks and scene spec read from their files.
  FrameTruth ReadFrame(int im_id) const;
  // The same without reading any image (image fields stay empty) and without the scene spec.
  FrameTruth ReadFrameTruth(int im_id) const;
  // ReadFrameTruth with the two grey images read: what a recogniser needs of a frame (depth,
  // masks, RGB and the scene spec stay unread; decoding them was most of the time
  // `palletlab recognize` spent reading). Throws as ReadFrame for a missing or malformed image,
  // or when the two differ in size.
  FrameTruth ReadFrameGray(int im_id) const;

  std::vector<cad::Part> ReadModels() const;
  std::map<int, ModelInfo> ReadModelsInfo() const;
  StereoCalibration ReadCalibration() const;
  // The file ReadCalibration reads (for messages that name it).
  std::filesystem::path CalibrationFile() const { return folder_ / kCalibrationFile; }

 private:
  std::filesystem::path folder_;
  bool has_ground_truth_ = false;
  PngLimits png_limits_;
  DatasetInfo info_;
  std::map<int, int> scene_of_frame_;      // im_id → scene_id
  std::map<int, FrameTruth> frame_truth_;  // im_id → truth without images
};

// Throws std::runtime_error when a grey image of `frame` (read with ReadFrameGray) is not of
// the size of its camera in `rig` (from the calibration file `calibration_source`): the
// calibration's intrinsics then describe another image, and every reconstruction from it would be
// wrong without a sign.
void CheckGrayImagesMatchRig(const FrameTruth& frame,
                             const StereoRig& rig,
                             const std::string& calibration_source);

}  // namespace palletlab::scenes
