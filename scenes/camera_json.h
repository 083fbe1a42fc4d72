// JSON form of cameras and stereo rigs, shared by scene specs and dataset
// metadata. Internal to scenes/ (nlohmann_json stays inside this layer).
//   camera: {"width_px", "height_px", "fx", "fy", "cx", "cy",
//            "distortion": [k1, k2, p1, p2, k3], "world_from_cam": {"R": [9],
//            "t": [3]}}
//   rig:    {"left": camera, "right": camera}
#pragma once

#include <nlohmann/json.hpp>

#include "scenes/json_reader.h"
#include "scenes/stereo_rig.h"

namespace palletlab::scenes {

PinholeCamera ReadPinholeCamera(const nlohmann::json& value, const JsonLocation& at);
nlohmann::json PinholeCameraToJson(const PinholeCamera& camera);

// A rig; missing cameras keep those of DefaultRig(). Runs PinholeCamera::Check
// on both.
StereoRig ReadStereoRig(const nlohmann::json& value, const JsonLocation& at);
nlohmann::json StereoRigToJson(const StereoRig& rig);

}  // namespace palletlab::scenes
