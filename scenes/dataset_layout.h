// The dataset layout on disk (DESIGN §3.2): BOP-compatible, the stereo pair stored as two sensors
// ("_left", "_right" suffixes), key names and units as the BOP toolkit's bop_datasets_format.md.
// This header holds the ground truth of one frame as plain structs and the naming of every file.
//
// Frame organisation: frame `im_id` (0, 1, 2, ...) lives in the BOP scene folder
// test/SSSSSS/ with scene_id = im_id / frames_per_scene (1000 by default); im_ids are global, so
// an im_id names one frame of the whole dataset. The folder-level JSON files (scene_camera_*.json,
// scene_gt_*.json, ...) hold every finished frame of their folder; see scenes/dataset_writer.h
// for how they are assembled safely while frames are written in parallel.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "scenes/feature_truth.h"
#include "scenes/image_png.h"
#include "scenes/scene.h"

namespace palletlab::scenes {

inline constexpr int kDefaultFramesPerScene = 1000;

// BOP scene_camera entry of one view.
struct SceneCamera {
  Eigen::Matrix3d cam_K = Eigen::Matrix3d::Identity();      // pixels
  Eigen::Matrix3d cam_R_w2c = Eigen::Matrix3d::Identity();  // cam_from_world rotation
  Eigen::Vector3d cam_t_w2c_mm = Eigen::Vector3d::Zero();   // cam_from_world translation, mm
  double depth_scale = 0.1;                                 // depth_mm = PNG value × depth_scale

  bool operator==(const SceneCamera&) const = default;
};

// BOP scene_gt entry of one instance in one view: the pose cam_from_model.
struct GtPose {
  int obj_id = 0;
  Eigen::Matrix3d cam_R_m2c = Eigen::Matrix3d::Identity();
  Eigen::Vector3d cam_t_m2c_mm = Eigen::Vector3d::Zero();  // mm

  bool operator==(const GtPose&) const = default;
};

// BOP scene_gt_info entry of one instance in one view, plus our exact visibility.
struct GtInfo {
  Eigen::Vector4i bbox_obj = Eigen::Vector4i(-1, -1, -1, -1);    // x, y, width, height; pixels
  Eigen::Vector4i bbox_visib = Eigen::Vector4i(-1, -1, -1, -1);  // of the visible mask
  int px_count_all = 0;      // pixels of the instance's silhouette without occlusion
  int px_count_valid = 0;    // of those, pixels with a valid depth
  int px_count_visib = 0;    // pixels where the instance is visible
  double visib_fract = 0.0;  // px_count_visib / px_count_all (BOP)
  // Our key "visib_fract_exact": the visible fraction of the instance's projected area from the
  // renderer's ray tracer at sub-pixel resolution, not from masks (sim/ defines the sampling).
  double visib_fract_exact = 0.0;

  bool operator==(const GtInfo&) const = default;
};

// scene_gt_world entry of one instance (the same for both views).
struct GtWorld {
  int obj_id = 0;
  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();  // mm
  int stable_pose = -1;  // index into the part's stable poses; −1 when the pose was explicit
  double yaw_deg = 0.0;  // yaw about world z applied to the stable pose, degrees

  bool operator==(const GtWorld& other) const {
    return obj_id == other.obj_id && world_from_part.matrix() == other.world_from_part.matrix() &&
           stable_pose == other.stable_pose && yaw_deg == other.yaw_deg;
  }
};

// Everything one camera of a frame sees. `gt`, `gt_info`, `masks`, `masks_visib` and `features`
// are indexed by gt index (the order of the instances, the same in both views).
struct ViewTruth {
  SceneCamera camera;
  std::vector<GtPose> gt;
  std::vector<GtInfo> gt_info;
  GrayImage gray;
  // BOP rgb/: the colour image when the scene's sensor is RGB (then `gray` is its luma), else
  // empty.
  RgbImage rgb;
  DepthImage depth;
  std::vector<GrayImage> masks;        // BOP mask/: silhouette without occlusion, 0 / 255
  std::vector<GrayImage> masks_visib;  // BOP mask_visib/: visible part, 0 / 255
  ViewFeatures features;

  bool operator==(const ViewTruth&) const = default;
};

// One stereo frame with its complete ground truth.
struct FrameTruth {
  int im_id = 0;
  ViewTruth left;
  ViewTruth right;
  std::vector<GtWorld> world;  // gt index order
  Scene scene;                 // the scene spec the frame was rendered from

  // Throws std::invalid_argument naming the field when the per-instance arrays disagree in
  // length, images are missing or of different sizes, or im_id is negative.
  void Check() const;
};

// dataset.json: what the dataset was made from. A resumed generation must present the same.
struct DatasetModelEntry {
  int obj_id = 0;
  std::string name;  // catalogue name or mesh file

  bool operator==(const DatasetModelEntry&) const = default;
};

struct DatasetInfo {
  // The dataset spec, JSON text. Stored as JSON inside dataset.json; read back in nlohmann's
  // compact form (keys sorted, no spaces).
  std::string spec_json = "{}";
  std::string generator_version;
  std::uint64_t seed = 0;
  std::vector<DatasetModelEntry> models;
  // Versions of the libraries that shape the bytes written (OpenCV's PNG encoder, ...); the
  // writer fills them with LibraryVersions().
  std::map<std::string, std::string> library_versions;
  int frames_per_scene = kDefaultFramesPerScene;  // frames per test/SSSSSS/ folder

  bool operator==(const DatasetInfo&) const = default;
};

// {"opencv": "4.6.0", "eigen": "3.4.0", "nlohmann_json": "3.11.2"} of this build.
std::map<std::string, std::string> LibraryVersions();

// dataset.json text (spec_json embedded as JSON; throws std::invalid_argument when it is not
// JSON), and its strict reader (errors name `file` and the JSON path).
std::string DatasetInfoToJson(const DatasetInfo& info);
DatasetInfo DatasetInfoFromJson(const std::string& text, const std::string& file);

enum class Side { kLeft, kRight };

std::string_view SideSuffix(Side side);  // "left" / "right"

// File naming (all relative to the dataset folder).
std::string SixDigits(int number);  // "000042"; throws std::invalid_argument outside [0, 999999]
int SceneIdOfFrame(int im_id, int frames_per_scene);
std::filesystem::path SceneFolder(int scene_id);  // "test/000000"
// Paths inside a scene folder:
std::filesystem::path GrayFile(Side side, int im_id);   // "gray_left/000042.png"
std::filesystem::path RgbFile(Side side, int im_id);    // "rgb_left/000042.png" (RGB sensors)
std::filesystem::path DepthFile(Side side, int im_id);  // "depth_left/000042.png"
std::filesystem::path MaskFile(Side side, int im_id, int gt_index, bool visib);
std::filesystem::path SceneSpecFile(int im_id);  // "scenes/000042.json"
std::filesystem::path StagingFile(int im_id);    // ".frames/000042.json"
inline constexpr const char* kManifestFile = "manifest.json";
inline constexpr const char* kCalibrationFile = "calibration.yml";  // in the dataset folder
// The folder-level JSON files, by the BOP name without suffix: scene_camera, scene_gt,
// scene_gt_info, features (each _left / _right) and scene_gt_world.
std::filesystem::path FolderJsonFile(const std::string& kind, Side side);  // "scene_gt_left.json"
inline constexpr const char* kSceneGtWorldFile = "scene_gt_world.json";

std::ostream& operator<<(std::ostream& os, Side side);
std::ostream& operator<<(std::ostream& os, const DatasetInfo& info);
std::ostream& operator<<(std::ostream& os, const SceneCamera& camera);
std::ostream& operator<<(std::ostream& os, const GtPose& pose);
std::ostream& operator<<(std::ostream& os, const GtInfo& info);
std::ostream& operator<<(std::ostream& os, const GtWorld& world);
std::ostream& operator<<(std::ostream& os, const ViewTruth& view);
std::ostream& operator<<(std::ostream& os, const FrameTruth& frame);

}  // namespace palletlab::scenes
