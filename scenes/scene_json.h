// Scene specs as JSON files (DESIGN §3.1), read strictly: unknown keys and
// wrong types are errors naming the file, the JSON path and the expected type;
// missing keys keep the defaults of scenes/scene.h. Writing then reading gives
// back exactly the same scene (doubles are written with round-trip precision).
#pragma once

#include <filesystem>
#include <string>

#include "scenes/scene.h"

namespace palletlab::scenes {

// Parses a scene from JSON text; `source` names it in error messages (usually
// the file path). Runs CheckFields; throws std::runtime_error on any problem.
Scene SceneFromJson(const std::string& text, const std::string& source);

// Reads and parses a scene file; errors name the file. A relative mesh_file is taken relative to
// the file's folder and made absolute, so that the scene means the same mesh wherever it is
// rendered from (the current directory, a dataset spec's folder, a dataset's scenes/).
Scene ReadSceneFile(const std::filesystem::path& file);

// The scene as pretty-printed JSON with every field written out.
std::string SceneToJson(const Scene& scene);

}  // namespace palletlab::scenes
