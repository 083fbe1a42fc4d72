#include "scenes/dataset_reader.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "cad/file_io.h"
#include "scenes/bop_json.h"
#include "scenes/scene_json.h"

namespace palletlab::scenes {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::size_t kMaxJsonBytes = std::size_t{1} << 30;

std::map<int, json> ReadFrameMapFile(const fs::path& file) {
  return ParseFrameMap(cad::ReadFileCapped(file, kMaxJsonBytes), file.string());
}

// Reads every folder-level file of `scene_folder` into `frames` (keyed by im_id).
// Returns whether the folder has ground truth.
bool ReadSceneFolder(const fs::path& scene_folder,
                     int scene_id,
                     std::map<int, FrameTruth>& frames,
                     std::map<int, int>& scene_of_frame) {
  const fs::path camera_file = scene_folder / FolderJsonFile("scene_camera", Side::kLeft);
  const std::map<int, json> cameras_left = ReadFrameMapFile(camera_file);
  std::map<int, FrameTruth> folder_frames;
  for (const auto& [im_id, value] : cameras_left) folder_frames[im_id].im_id = im_id;

  // Each file must list exactly the frames of scene_camera_left.json; `read` fills one frame.
  const auto read_file = [&](const fs::path& file, const auto& read) {
    const std::map<int, json> entries = ReadFrameMapFile(file);
    const JsonLocation root{file.string(), ""};
    for (const auto& [im_id, value] : entries) {
      if (!folder_frames.count(im_id)) {
        ThrowJsonError(root.Child(std::to_string(im_id)),
                       "im_id is not in " + camera_file.filename().string());
      }
      read(folder_frames[im_id], value, root.Child(std::to_string(im_id)));
    }
    for (const auto& [im_id, frame] : folder_frames) {
      if (!entries.count(im_id)) {
        ThrowJsonError(root,
                       "im_id " + std::to_string(im_id) + " of " + camera_file.filename().string() +
                           " is missing");
      }
    }
  };
  // The ground-truth files come as a set: a folder of images and cameras alone (real images, or
  // a dataset whose truth was withheld) is read with no instances in any frame; one with only
  // some of them is incomplete, and read_file names the first missing one.
  const std::vector<fs::path> truth_files = {
      scene_folder / FolderJsonFile("scene_gt", Side::kLeft),
      scene_folder / FolderJsonFile("scene_gt", Side::kRight),
      scene_folder / FolderJsonFile("scene_gt_info", Side::kLeft),
      scene_folder / FolderJsonFile("scene_gt_info", Side::kRight),
      scene_folder / FolderJsonFile("features", Side::kLeft),
      scene_folder / FolderJsonFile("features", Side::kRight),
      scene_folder / kSceneGtWorldFile};
  const bool has_truth = std::any_of(truth_files.begin(),
                                     truth_files.end(),
                                     [](const fs::path& file) { return fs::exists(file); });
  for (const Side side : {Side::kLeft, Side::kRight}) {
    const auto view = [side](FrameTruth& frame) -> ViewTruth& {
      return side == Side::kLeft ? frame.left : frame.right;
    };
    read_file(scene_folder / FolderJsonFile("scene_camera", side),
              [&](FrameTruth& frame, const json& value, const JsonLocation& at) {
                view(frame).camera = ReadSceneCamera(value, at);
              });
    if (!has_truth) continue;
    read_file(scene_folder / FolderJsonFile("scene_gt", side),
              [&](FrameTruth& frame, const json& value, const JsonLocation& at) {
                view(frame).gt = ReadJsonArray(value, at, &ReadGtPose);
              });
    read_file(scene_folder / FolderJsonFile("scene_gt_info", side),
              [&](FrameTruth& frame, const json& value, const JsonLocation& at) {
                view(frame).gt_info = ReadJsonArray(value, at, &ReadGtInfo);
              });
    read_file(scene_folder / FolderJsonFile("features", side),
              [&](FrameTruth& frame, const json& value, const JsonLocation& at) {
                view(frame).features = ReadJsonArray(value, at, &ReadInstanceFeatures);
              });
  }
  if (has_truth) {
    read_file(scene_folder / kSceneGtWorldFile,
              [&](FrameTruth& frame, const json& value, const JsonLocation& at) {
                frame.world = ReadJsonArray(value, at, &ReadGtWorld);
              });
  }

  for (auto& [im_id, frame] : folder_frames) {
    const size_t n = frame.world.size();
    for (const ViewTruth* v : {&frame.left, &frame.right}) {
      if (v->gt.size() != n || v->gt_info.size() != n || v->features.size() != n) {
        throw std::runtime_error(scene_folder.string() + ": im_id " + std::to_string(im_id) +
                                 ": scene_gt, scene_gt_info, features and scene_gt_world list "
                                 "different numbers of instances");
      }
    }
    if (!scene_of_frame.emplace(im_id, scene_id).second) {
      throw std::runtime_error(scene_folder.string() + ": im_id " + std::to_string(im_id) +
                               " also appears in scene " +
                               std::to_string(scene_of_frame.at(im_id)));
    }
    frames.emplace(im_id, std::move(frame));
  }
  return has_truth;
}

}  // namespace

DatasetReader::DatasetReader(const fs::path& folder, const PngLimits& png_limits)
    : folder_(folder), png_limits_(png_limits) {
  png_limits_.Check();
  const fs::path info_file = folder_ / "dataset.json";
  info_ = DatasetInfoFromJson(cad::ReadFileCapped(info_file, kMaxJsonBytes), info_file.string());
  const fs::path test_folder = folder_ / "test";
  if (!fs::is_directory(test_folder)) return;  // a dataset without frames yet
  std::vector<fs::path> scene_folders;
  for (const fs::directory_entry& entry : fs::directory_iterator(test_folder)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && name.size() == 6 &&
        name.find_first_not_of("0123456789") == std::string::npos) {
      scene_folders.push_back(entry.path());
    }
  }
  std::sort(scene_folders.begin(), scene_folders.end());
  for (const fs::path& scene_folder : scene_folders) {
    has_ground_truth_ |= ReadSceneFolder(
        scene_folder, std::stoi(scene_folder.filename().string()), frame_truth_, scene_of_frame_);
  }
}

std::vector<int> DatasetReader::FrameIds() const {
  std::vector<int> ids;
  for (const auto& [im_id, scene_id] : scene_of_frame_) ids.push_back(im_id);
  return ids;
}

int DatasetReader::SceneIdOf(int im_id) const {
  const auto it = scene_of_frame_.find(im_id);
  if (it == scene_of_frame_.end()) {
    throw std::invalid_argument("DatasetReader: no frame with im_id " + std::to_string(im_id));
  }
  return it->second;
}

FrameTruth DatasetReader::ReadFrameTruth(int im_id) const {
  SceneIdOf(im_id);
  return frame_truth_.at(im_id);
}

FrameTruth DatasetReader::ReadFrameGray(int im_id) const {
  FrameTruth frame = ReadFrameTruth(im_id);
  const fs::path scene_folder = folder_ / SceneFolder(SceneIdOf(im_id));
  frame.left.gray = ReadGrayPngFile(scene_folder / GrayFile(Side::kLeft, im_id), png_limits_);
  frame.right.gray = ReadGrayPngFile(scene_folder / GrayFile(Side::kRight, im_id), png_limits_);
  if (frame.left.gray.width_px != frame.right.gray.width_px ||
      frame.left.gray.height_px != frame.right.gray.height_px) {
    throw std::runtime_error(scene_folder.string() + ": im_id " + std::to_string(im_id) +
                             ": the left and right grey images differ in size");
  }
  return frame;
}

FrameTruth DatasetReader::ReadFrame(int im_id) const {
  FrameTruth frame = ReadFrameTruth(im_id);
  const fs::path scene_folder = folder_ / SceneFolder(SceneIdOf(im_id));
  frame.scene = ReadSceneFile(scene_folder / SceneSpecFile(im_id));
  for (const Side side : {Side::kLeft, Side::kRight}) {
    ViewTruth& view = side == Side::kLeft ? frame.left : frame.right;
    view.gray = ReadGrayPngFile(scene_folder / GrayFile(side, im_id), png_limits_);
    if (frame.scene.sensor.rgb) {
      view.rgb = ReadRgbPngFile(scene_folder / RgbFile(side, im_id), png_limits_);
    }
    view.depth = ReadDepthPngFile(scene_folder / DepthFile(side, im_id), png_limits_);
    for (size_t i = 0; i < view.gt.size(); ++i) {
      view.masks.push_back(ReadGrayPngFile(
          scene_folder / MaskFile(side, im_id, static_cast<int>(i), false), png_limits_));
      view.masks_visib.push_back(ReadGrayPngFile(
          scene_folder / MaskFile(side, im_id, static_cast<int>(i), true), png_limits_));
    }
  }
  try {
    frame.Check();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(scene_folder.string() + ": im_id " + std::to_string(im_id) + ": " +
                             e.what());
  }
  return frame;
}

std::vector<cad::Part> DatasetReader::ReadModels() const {
  return ReadModelFiles(folder_ / "models");
}

std::map<int, ModelInfo> DatasetReader::ReadModelsInfo() const {
  return ReadModelsInfoFile(folder_ / "models" / "models_info.json");
}

StereoCalibration DatasetReader::ReadCalibration() const {
  return ReadCalibrationFile(CalibrationFile());
}

void CheckGrayImagesMatchRig(const FrameTruth& frame,
                             const StereoRig& rig,
                             const std::string& calibration_source) {
  const auto check = [&](const GrayImage& image, const PinholeCamera& camera, const char* side) {
    if (image.width_px == camera.width_px && image.height_px == camera.height_px) return;
    throw std::runtime_error(
        "im_id " + std::to_string(frame.im_id) + ": the " + side + " grey image is " +
        std::to_string(image.width_px) + " x " + std::to_string(image.height_px) + " pixels, but " +
        calibration_source + " describes a " + side + " camera of " +
        std::to_string(camera.width_px) + " x " + std::to_string(camera.height_px));
  };
  check(frame.left.gray, rig.left, "left");
  check(frame.right.gray, rig.right, "right");
}

}  // namespace palletlab::scenes
