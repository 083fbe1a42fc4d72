// JSON form of the per-frame ground truth of the dataset layout (DESIGN §3.2), with the key names
// and units of the BOP toolkit's docs/bop_datasets_format.md: scene_camera, scene_gt,
// scene_gt_info (plus our "visib_fract_exact"), and ours: scene_gt_world and features. The
// folder-level files map "<im_id>" (a plain integer as a string) to one frame's entry.
// Internal to scenes/ (the only layer that sees nlohmann_json); readers are strict (json_reader.h).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scenes/dataset_layout.h"
#include "scenes/json_reader.h"

namespace palletlab::scenes {

nlohmann::json ToJson(const SceneCamera& camera);  // {cam_K, cam_R_w2c, cam_t_w2c, depth_scale}
nlohmann::json ToJson(const GtPose& pose);         // {obj_id, cam_R_m2c, cam_t_m2c}
nlohmann::json ToJson(const GtInfo& info);         // {bbox_obj, bbox_visib, px_count_*, ...}
nlohmann::json ToJson(const GtWorld& world);  // {obj_id, world_from_part, stable_pose, yaw_deg}
nlohmann::json ToJson(const InstanceFeatures& features);  // {lines: [...], circles: [...]}

// Strict readers: every BOP key is required (a BOP file without it is not a BOP file); unknown
// keys are errors naming the file and JSON path.
SceneCamera ReadSceneCamera(const nlohmann::json& value, const JsonLocation& at);
GtPose ReadGtPose(const nlohmann::json& value, const JsonLocation& at);
GtInfo ReadGtInfo(const nlohmann::json& value, const JsonLocation& at);
GtWorld ReadGtWorld(const nlohmann::json& value, const JsonLocation& at);
InstanceFeatures ReadInstanceFeatures(const nlohmann::json& value, const JsonLocation& at);

// An array of entries, each read by `read_element`.
template <typename T>
std::vector<T> ReadJsonArray(const nlohmann::json& value,
                             const JsonLocation& at,
                             T (*read_element)(const nlohmann::json&, const JsonLocation&)) {
  if (!value.is_array()) ThrowJsonError(at, "expected an array, got " + JsonTypeName(value));
  std::vector<T> out;
  out.reserve(value.size());
  for (size_t i = 0; i < value.size(); ++i) out.push_back(read_element(value[i], at.Child(i)));
  return out;
}

// A folder-level file's text: one "<im_id>": entry per line, im_ids in increasing order (the
// style of the BOP toolkit's save_json), entries compact with round-trip precision doubles.
std::string DumpFrameMap(const std::map<int, nlohmann::json>& entries);

// Parses a folder-level file: the top level must be an object whose keys are non-negative
// integers written plainly ("0", "17"; not "007"). Errors name `file` and the key.
std::map<int, nlohmann::json> ParseFrameMap(const std::string& text, const std::string& file);

}  // namespace palletlab::scenes
