// A scene as a JSON value inside a larger document (the base scene of a dataset spec), with the
// same strict reading as scenes/scene_json.h and error paths relative to the enclosing file.
// Internal to scenes/ (it exposes nlohmann_json).
#pragma once

#include <nlohmann/json.hpp>

#include "scenes/json_reader.h"
#include "scenes/scene.h"

namespace palletlab::scenes {

// Reads the scene object `value` at `at`: missing keys keep DefaultScene()'s values; runs
// CheckFields. Throws std::runtime_error naming at.file and the JSON path.
Scene SceneFromJsonValue(const nlohmann::json& value, const JsonLocation& at);

// The scene as a JSON object with every field written out (SceneToJson is its dump).
nlohmann::json SceneToJsonValue(const Scene& scene);

}  // namespace palletlab::scenes
