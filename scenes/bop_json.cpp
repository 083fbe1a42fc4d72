#include "scenes/bop_json.h"

#include <charconv>
#include <sstream>
#include <string>

namespace palletlab::scenes {
namespace {

using nlohmann::json;

json ToJson(const Eigen::Vector4i& v) { return json::array({v[0], v[1], v[2], v[3]}); }

Eigen::Vector4i ReadBox(const json& value, const JsonLocation& at) {
  if (!value.is_array() || value.size() != 4) {
    ThrowJsonError(
        at, "expected an array of 4 integers (x, y, width, height), got " + JsonTypeName(value));
  }
  Eigen::Vector4i box;
  for (int i = 0; i < 4; ++i) ReadJsonValue(value[i], at.Child(i), box[i]);
  return box;
}

template <int N>
Eigen::Matrix<double, N, 1> ReadFixed(const json& value, const JsonLocation& at) {
  std::vector<double> numbers;
  ReadJsonValue(value, at, numbers);
  if (numbers.size() != N) {
    ThrowJsonError(
        at, "expected " + std::to_string(N) + " numbers, got " + std::to_string(numbers.size()));
  }
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(numbers.data());
}

template <int N>
json FixedToJson(const Eigen::Matrix<double, N, 1>& v) {
  json out = json::array();
  for (int i = 0; i < N; ++i) out.push_back(v[i]);
  return out;
}

ProjectedEdge ReadProjectedEdge(const json& value, const JsonLocation& at) {
  ProjectedEdge edge;
  JsonObjectReader reader(value, at);
  reader.Required("model_edge", edge.model_edge);
  const JsonLocation segments_at = at.Child("segments_px");
  const json& segments = reader.Get("segments_px");
  if (!segments.is_array()) ThrowJsonError(segments_at, "expected an array of [x0, y0, x1, y1]");
  for (size_t i = 0; i < segments.size(); ++i) {
    edge.segments_px.push_back(ReadFixed<4>(segments[i], segments_at.Child(i)));
  }
  reader.Finish();
  return edge;
}

ProjectedCircle ReadProjectedCircle(const json& value, const JsonLocation& at) {
  ProjectedCircle circle;
  JsonObjectReader reader(value, at);
  reader.Required("model_circle", circle.model_circle);
  circle.conic = ReadFixed<6>(reader.Get("conic"), at.Child("conic"));
  const JsonLocation arcs_at = at.Child("visible_arcs_rad");
  const json& arcs = reader.Get("visible_arcs_rad");
  if (!arcs.is_array()) ThrowJsonError(arcs_at, "expected an array of [t0, t1]");
  for (size_t i = 0; i < arcs.size(); ++i) {
    circle.visible_arcs_rad.push_back(ReadFixed<2>(arcs[i], arcs_at.Child(i)));
  }
  reader.Finish();
  return circle;
}

}  // namespace

nlohmann::json ToJson(const SceneCamera& camera) {
  return {{"cam_K", ToJson(camera.cam_K)},
          {"cam_R_w2c", ToJson(camera.cam_R_w2c)},
          {"cam_t_w2c", ToJson(camera.cam_t_w2c_mm)},
          {"depth_scale", camera.depth_scale}};
}

nlohmann::json ToJson(const GtPose& pose) {
  return {{"obj_id", pose.obj_id},
          {"cam_R_m2c", ToJson(pose.cam_R_m2c)},
          {"cam_t_m2c", ToJson(pose.cam_t_m2c_mm)}};
}

nlohmann::json ToJson(const GtInfo& info) {
  return {{"bbox_obj", ToJson(info.bbox_obj)},
          {"bbox_visib", ToJson(info.bbox_visib)},
          {"px_count_all", info.px_count_all},
          {"px_count_valid", info.px_count_valid},
          {"px_count_visib", info.px_count_visib},
          {"visib_fract", info.visib_fract},
          {"visib_fract_exact", info.visib_fract_exact}};
}

nlohmann::json ToJson(const GtWorld& world) {
  return {{"obj_id", world.obj_id},
          {"world_from_part", ToJson(world.world_from_part)},
          {"stable_pose", world.stable_pose},
          {"yaw_deg", world.yaw_deg}};
}

nlohmann::json ToJson(const InstanceFeatures& features) {
  json lines = json::array();
  for (const ProjectedEdge& edge : features.lines) {
    json segments = json::array();
    for (const Eigen::Vector4d& s : edge.segments_px) segments.push_back(FixedToJson<4>(s));
    lines.push_back({{"model_edge", edge.model_edge}, {"segments_px", segments}});
  }
  json circles = json::array();
  for (const ProjectedCircle& circle : features.circles) {
    json arcs = json::array();
    for (const Eigen::Vector2d& arc : circle.visible_arcs_rad) arcs.push_back(ToJson(arc));
    circles.push_back({{"model_circle", circle.model_circle},
                       {"conic", FixedToJson<6>(circle.conic)},
                       {"visible_arcs_rad", arcs}});
  }
  return {{"lines", lines}, {"circles", circles}};
}

namespace {

// A BOP intrinsic matrix: [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0.
void RequireIntrinsics(const Eigen::Matrix3d& k, const JsonLocation& at) {
  if (!(k(0, 0) > 0.0) || !(k(1, 1) > 0.0) || k(1, 0) != 0.0 || k(2, 0) != 0.0 || k(2, 1) != 0.0 ||
      k(2, 2) != 1.0) {
    std::ostringstream message;
    message << "not an intrinsic matrix [fx s cx, 0 fy cy, 0 0 1] with fx, fy > 0 (fx " << k(0, 0)
            << ", fy " << k(1, 1) << ", bottom row " << k(2, 0) << " " << k(2, 1) << " " << k(2, 2)
            << ")";
    ThrowJsonError(at, message.str());
  }
}

void RequireFraction(double value, const JsonLocation& at) {
  if (!(value >= 0.0 && value <= 1.0)) {
    ThrowJsonError(at, "expected a fraction in [0, 1], got " + std::to_string(value));
  }
}

void RequireNonNegative(int value, const JsonLocation& at) {
  if (value < 0) ThrowJsonError(at, "expected a count >= 0, got " + std::to_string(value));
}

}  // namespace

SceneCamera ReadSceneCamera(const nlohmann::json& value, const JsonLocation& at) {
  SceneCamera camera;
  JsonObjectReader(value, at)
      .Required("cam_K", camera.cam_K)
      .Required("cam_R_w2c", camera.cam_R_w2c)
      .Required("cam_t_w2c", camera.cam_t_w2c_mm)
      .Required("depth_scale", camera.depth_scale)
      .Finish();
  RequireIntrinsics(camera.cam_K, at.Child("cam_K"));
  RequireRotation(camera.cam_R_w2c, kTextRotationTolerance, at.Child("cam_R_w2c"));
  if (!(camera.depth_scale > 0.0)) {
    ThrowJsonError(
        at.Child("depth_scale"),
        "expected a scale > 0 (mm per depth PNG unit), got " + std::to_string(camera.depth_scale));
  }
  return camera;
}

GtPose ReadGtPose(const nlohmann::json& value, const JsonLocation& at) {
  GtPose pose;
  JsonObjectReader(value, at)
      .Required("obj_id", pose.obj_id)
      .Required("cam_R_m2c", pose.cam_R_m2c)
      .Required("cam_t_m2c", pose.cam_t_m2c_mm)
      .Finish();
  if (pose.obj_id < 1) {
    ThrowJsonError(at.Child("obj_id"),
                   "expected a BOP object id >= 1, got " + std::to_string(pose.obj_id));
  }
  RequireRotation(pose.cam_R_m2c, kTextRotationTolerance, at.Child("cam_R_m2c"));
  return pose;
}

GtInfo ReadGtInfo(const nlohmann::json& value, const JsonLocation& at) {
  GtInfo info;
  JsonObjectReader reader(value, at);
  info.bbox_obj = ReadBox(reader.Get("bbox_obj"), at.Child("bbox_obj"));
  info.bbox_visib = ReadBox(reader.Get("bbox_visib"), at.Child("bbox_visib"));
  reader.Required("px_count_all", info.px_count_all)
      .Required("px_count_valid", info.px_count_valid)
      .Required("px_count_visib", info.px_count_visib)
      .Required("visib_fract", info.visib_fract)
      .Optional("visib_fract_exact", info.visib_fract_exact)  // absent in other BOP datasets
      .Finish();
  RequireNonNegative(info.px_count_all, at.Child("px_count_all"));
  RequireNonNegative(info.px_count_valid, at.Child("px_count_valid"));
  RequireNonNegative(info.px_count_visib, at.Child("px_count_visib"));
  RequireFraction(info.visib_fract, at.Child("visib_fract"));
  RequireFraction(info.visib_fract_exact, at.Child("visib_fract_exact"));
  return info;
}

GtWorld ReadGtWorld(const nlohmann::json& value, const JsonLocation& at) {
  GtWorld world;
  JsonObjectReader(value, at)
      .Required("obj_id", world.obj_id)
      .Required("world_from_part", world.world_from_part)
      .Required("stable_pose", world.stable_pose)
      .Required("yaw_deg", world.yaw_deg)
      .Finish();
  if (world.obj_id < 1) {
    ThrowJsonError(at.Child("obj_id"),
                   "expected a BOP object id >= 1, got " + std::to_string(world.obj_id));
  }
  if (world.stable_pose < -1) {
    ThrowJsonError(at.Child("stable_pose"),
                   "expected a stable-pose index >= 0, or -1 for an explicit pose, got " +
                       std::to_string(world.stable_pose));
  }
  return world;
}

InstanceFeatures ReadInstanceFeatures(const nlohmann::json& value, const JsonLocation& at) {
  InstanceFeatures features;
  JsonObjectReader reader(value, at);
  features.lines = ReadJsonArray(reader.Get("lines"), at.Child("lines"), &ReadProjectedEdge);
  features.circles =
      ReadJsonArray(reader.Get("circles"), at.Child("circles"), &ReadProjectedCircle);
  reader.Finish();
  return features;
}

std::string DumpFrameMap(const std::map<int, nlohmann::json>& entries) {
  std::string text = "{";
  bool first = true;
  for (const auto& [im_id, entry] : entries) {
    text += first ? "\n" : ",\n";
    first = false;
    text += "  \"" + std::to_string(im_id) + "\": " + entry.dump();
  }
  text += entries.empty() ? "}\n" : "\n}\n";
  return text;
}

std::map<int, nlohmann::json> ParseFrameMap(const std::string& text, const std::string& file) {
  const json root = ParseJsonText(text, file);
  const JsonLocation at{file, ""};
  if (!root.is_object()) ThrowJsonError(at, "expected an object keyed by im_id");
  std::map<int, json> entries;
  for (const auto& [key, value] : root.items()) {
    int im_id = -1;
    const auto [end, error] = std::from_chars(key.data(), key.data() + key.size(), im_id);
    const bool plain = error == std::errc() && end == key.data() + key.size() && im_id >= 0 &&
                       std::to_string(im_id) == key;
    if (!plain) ThrowJsonError(at.Child(key), "key is not an im_id (a plain non-negative integer)");
    entries.emplace(im_id, value);
  }
  return entries;
}

}  // namespace palletlab::scenes
