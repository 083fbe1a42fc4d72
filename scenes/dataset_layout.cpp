#include "scenes/dataset_layout.h"

#include <nlohmann/json.hpp>
#include <opencv2/core/version.hpp>
#include <stdexcept>

#include "scenes/json_reader.h"
#include "scenes/scene_json.h"

namespace palletlab::scenes {
namespace {

void Require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("FrameTruth: " + message);
}

void CheckView(const ViewTruth& view, const std::string& side, size_t instances) {
  Require(view.gt.size() == instances,
          side + ".gt has " + std::to_string(view.gt.size()) + " entries, world has " +
              std::to_string(instances));
  Require(view.gt_info.size() == instances, side + ".gt_info length differs from world");
  Require(view.masks.size() == instances, side + ".masks length differs from world");
  Require(view.masks_visib.size() == instances, side + ".masks_visib length differs from world");
  Require(view.features.size() == instances, side + ".features length differs from world");
  const auto well_formed = [](const auto& image) {
    return image.width_px > 0 && image.height_px > 0 &&
           image.pixels.size() == static_cast<size_t>(image.width_px) * image.height_px;
  };
  Require(well_formed(view.gray), side + ".gray is empty or its pixel count is wrong");
  Require(well_formed(view.depth), side + ".depth is empty or its pixel count is wrong");
  Require(view.rgb.Empty() || (view.rgb.width_px == view.gray.width_px &&
                               view.rgb.height_px == view.gray.height_px &&
                               view.rgb.pixels.size() ==
                                   static_cast<size_t>(view.rgb.width_px) * view.rgb.height_px * 3),
          side + ".rgb is malformed or not the size of gray");
  Require(view.depth.width_px == view.gray.width_px && view.depth.height_px == view.gray.height_px,
          side + ".depth size differs from gray");
  for (size_t i = 0; i < instances; ++i) {
    for (const GrayImage* mask : {&view.masks[i], &view.masks_visib[i]}) {
      Require(well_formed(*mask) && mask->width_px == view.gray.width_px &&
                  mask->height_px == view.gray.height_px,
              side + " mask " + std::to_string(i) + " is malformed or not the size of gray");
    }
  }
}

}  // namespace

void FrameTruth::Check() const {
  Require(im_id >= 0 && im_id <= 999999, "im_id must be in [0, 999999]");
  CheckView(left, "left", world.size());
  CheckView(right, "right", world.size());
  for (size_t i = 0; i < world.size(); ++i) {
    Require(left.gt[i].obj_id == world[i].obj_id && right.gt[i].obj_id == world[i].obj_id,
            "obj_id of instance " + std::to_string(i) + " differs between world, left, right");
  }
}

std::map<std::string, std::string> LibraryVersions() {
  const auto version = [](int major, int minor, int patch) {
    return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
  };
  return {
      {"opencv", CV_VERSION},
      {"eigen", version(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"nlohmann_json",
       version(
           NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH)}};
}

std::string DatasetInfoToJson(const DatasetInfo& info) {
  nlohmann::json spec;
  try {
    spec = nlohmann::json::parse(info.spec_json);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(std::string("DatasetInfo::spec_json is not JSON: ") + e.what());
  }
  nlohmann::json models = nlohmann::json::array();
  for (const DatasetModelEntry& m : info.models) {
    models.push_back({{"obj_id", m.obj_id}, {"name", m.name}});
  }
  const nlohmann::json root = {{"spec", spec},
                               {"generator_version", info.generator_version},
                               {"seed", info.seed},
                               {"models", models},
                               {"library_versions", info.library_versions},
                               {"frames_per_scene", info.frames_per_scene}};
  return root.dump(2) + "\n";
}

DatasetInfo DatasetInfoFromJson(const std::string& text, const std::string& file) {
  const nlohmann::json root = ParseJsonText(text, file);
  const JsonLocation at{file, ""};
  DatasetInfo info;
  JsonObjectReader reader(root, at);
  info.spec_json = reader.Get("spec").dump();
  reader.Required("generator_version", info.generator_version)
      .Required("seed", info.seed)
      .Required("frames_per_scene", info.frames_per_scene);
  if (info.frames_per_scene <= 0) ThrowJsonError(at.Child("frames_per_scene"), "must be positive");
  reader.OptionalArray<DatasetModelEntry>(
      "models", info.models, [](const nlohmann::json& value, const JsonLocation& where) {
        DatasetModelEntry entry;
        JsonObjectReader(value, where)
            .Required("obj_id", entry.obj_id)
            .Required("name", entry.name)
            .Finish();
        return entry;
      });
  if (const nlohmann::json* versions = reader.Find("library_versions")) {
    const JsonLocation versions_at = at.Child("library_versions");
    if (!versions->is_object()) ThrowJsonError(versions_at, "expected an object");
    for (const auto& [name, value] : versions->items()) {
      ReadJsonValue(value, versions_at.Child(name), info.library_versions[name]);
    }
  }
  reader.Finish();
  return info;
}

std::string_view SideSuffix(Side side) { return side == Side::kLeft ? "left" : "right"; }

std::string SixDigits(int number) {
  if (number < 0 || number > 999999) {
    throw std::invalid_argument("SixDigits: " + std::to_string(number) + " is outside [0, 999999]");
  }
  std::string text = std::to_string(number);
  return std::string(6 - text.size(), '0') + text;
}

int SceneIdOfFrame(int im_id, int frames_per_scene) {
  if (im_id < 0 || frames_per_scene <= 0) {
    throw std::invalid_argument("SceneIdOfFrame: im_id must be >= 0 and frames_per_scene > 0");
  }
  return im_id / frames_per_scene;
}

std::filesystem::path SceneFolder(int scene_id) {
  return std::filesystem::path("test") / SixDigits(scene_id);
}

std::filesystem::path GrayFile(Side side, int im_id) {
  return std::filesystem::path("gray_" + std::string(SideSuffix(side))) /
         (SixDigits(im_id) + ".png");
}

std::filesystem::path RgbFile(Side side, int im_id) {
  return std::filesystem::path("rgb_" + std::string(SideSuffix(side))) /
         (SixDigits(im_id) + ".png");
}

std::filesystem::path DepthFile(Side side, int im_id) {
  return std::filesystem::path("depth_" + std::string(SideSuffix(side))) /
         (SixDigits(im_id) + ".png");
}

std::filesystem::path MaskFile(Side side, int im_id, int gt_index, bool visib) {
  const std::string folder = (visib ? "mask_visib_" : "mask_") + std::string(SideSuffix(side));
  return std::filesystem::path(folder) / (SixDigits(im_id) + "_" + SixDigits(gt_index) + ".png");
}

std::filesystem::path SceneSpecFile(int im_id) {
  return std::filesystem::path("scenes") / (SixDigits(im_id) + ".json");
}

std::filesystem::path StagingFile(int im_id) {
  return std::filesystem::path(".frames") / (SixDigits(im_id) + ".json");
}

std::filesystem::path FolderJsonFile(const std::string& kind, Side side) {
  return kind + "_" + std::string(SideSuffix(side)) + ".json";
}

std::ostream& operator<<(std::ostream& os, Side side) { return os << SideSuffix(side); }

std::ostream& operator<<(std::ostream& os, const DatasetInfo& info) {
  return os << DatasetInfoToJson(info);
}

std::ostream& operator<<(std::ostream& os, const SceneCamera& camera) {
  const Eigen::IOFormat flat(
      Eigen::FullPrecision, Eigen::DontAlignCols, " ", " ", "", "", "[", "]");
  return os << "SceneCamera(cam_K=" << camera.cam_K.format(flat)
            << ", cam_R_w2c=" << camera.cam_R_w2c.format(flat)
            << ", cam_t_w2c_mm=" << camera.cam_t_w2c_mm.transpose().format(flat)
            << ", depth_scale=" << camera.depth_scale << ")";
}

std::ostream& operator<<(std::ostream& os, const GtPose& pose) {
  const Eigen::IOFormat flat(
      Eigen::FullPrecision, Eigen::DontAlignCols, " ", " ", "", "", "[", "]");
  return os << "GtPose(obj_id=" << pose.obj_id << ", cam_R_m2c=" << pose.cam_R_m2c.format(flat)
            << ", cam_t_m2c_mm=" << pose.cam_t_m2c_mm.transpose().format(flat) << ")";
}

std::ostream& operator<<(std::ostream& os, const GtInfo& info) {
  return os << "GtInfo(bbox_obj=" << info.bbox_obj.transpose()
            << ", bbox_visib=" << info.bbox_visib.transpose()
            << ", px_count_all=" << info.px_count_all << ", px_count_valid=" << info.px_count_valid
            << ", px_count_visib=" << info.px_count_visib << ", visib_fract=" << info.visib_fract
            << ", visib_fract_exact=" << info.visib_fract_exact << ")";
}

std::ostream& operator<<(std::ostream& os, const GtWorld& world) {
  return os << "GtWorld(obj_id=" << world.obj_id << ", world_from_part=\n"
            << world.world_from_part.matrix() << "\n, stable_pose=" << world.stable_pose
            << ", yaw_deg=" << world.yaw_deg << ")";
}

std::ostream& operator<<(std::ostream& os, const ViewTruth& view) {
  os << "ViewTruth(" << view.camera << ", gray=" << view.gray << ", rgb=" << view.rgb
     << ", depth=" << view.depth << ", instances=[";
  for (size_t i = 0; i < view.gt.size(); ++i) {
    os << (i ? ", " : "") << view.gt[i];
    if (i < view.gt_info.size()) os << " " << view.gt_info[i];
    if (i < view.features.size()) os << " " << view.features[i];
  }
  return os << "])";
}

std::ostream& operator<<(std::ostream& os, const FrameTruth& frame) {
  os << "FrameTruth(im_id=" << frame.im_id << ",\n left=" << frame.left
     << ",\n right=" << frame.right << ",\n world=[";
  for (size_t i = 0; i < frame.world.size(); ++i) os << (i ? ", " : "") << frame.world[i];
  return os << "],\n scene=" << SceneToJson(frame.scene) << ")";
}

}  // namespace palletlab::scenes
