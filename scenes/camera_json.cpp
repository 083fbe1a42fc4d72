#include "scenes/camera_json.h"

#include <stdexcept>

#include "scenes/default_rig.h"

namespace palletlab::scenes {

PinholeCamera ReadPinholeCamera(const nlohmann::json& value, const JsonLocation& at) {
  PinholeCamera camera;
  std::vector<double> distortion;
  JsonObjectReader reader(value, at);
  reader.Optional("width_px", camera.width_px)
      .Optional("height_px", camera.height_px)
      .Optional("fx", camera.intrinsics.fx)
      .Optional("fy", camera.intrinsics.fy)
      .Optional("cx", camera.intrinsics.cx)
      .Optional("cy", camera.intrinsics.cy)
      .Optional("distortion", distortion)
      .Optional("world_from_cam", camera.world_from_cam)
      .Finish();
  if (reader.Has("distortion")) {
    if (distortion.size() != 5) {
      ThrowJsonError(
          at.Child("distortion"),
          "expected 5 numbers [k1, k2, p1, p2, k3], got " + std::to_string(distortion.size()));
    }
    camera.distortion = {distortion[0], distortion[1], distortion[2], distortion[3], distortion[4]};
  }
  try {
    camera.Check();
  } catch (const std::invalid_argument& e) {
    ThrowJsonError(at, e.what());
  }
  return camera;
}

nlohmann::json PinholeCameraToJson(const PinholeCamera& camera) {
  const Distortion& d = camera.distortion;
  return {{"width_px", camera.width_px},
          {"height_px", camera.height_px},
          {"fx", camera.intrinsics.fx},
          {"fy", camera.intrinsics.fy},
          {"cx", camera.intrinsics.cx},
          {"cy", camera.intrinsics.cy},
          {"distortion", nlohmann::json::array({d.k1, d.k2, d.p1, d.p2, d.k3})},
          {"world_from_cam", ToJson(camera.world_from_cam)}};
}

StereoRig ReadStereoRig(const nlohmann::json& value, const JsonLocation& at) {
  StereoRig rig = DefaultRig();
  JsonObjectReader reader(value, at);
  if (const nlohmann::json* left = reader.Find("left"))
    rig.left = ReadPinholeCamera(*left, at.Child("left"));
  if (const nlohmann::json* right = reader.Find("right")) {
    rig.right = ReadPinholeCamera(*right, at.Child("right"));
  }
  reader.Finish();
  return rig;
}

nlohmann::json StereoRigToJson(const StereoRig& rig) {
  return {{"left", PinholeCameraToJson(rig.left)}, {"right", PinholeCameraToJson(rig.right)}};
}

}  // namespace palletlab::scenes
