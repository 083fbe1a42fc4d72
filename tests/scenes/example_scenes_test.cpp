// The example scene files under scenes/examples/ (the README points users at them) parse, resolve
// and pass scene validation, so they cannot rot as the scene format evolves.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "scenes/scene_geometry.h"
#include "scenes/scene_json.h"
#include "scenes/scene_validation.h"

namespace palletlab::scenes {
namespace {

std::vector<std::filesystem::path> ExampleFiles() {
  const std::filesystem::path folder =
      std::filesystem::path(PALLETLAB_SOURCE_DIR) / "scenes" / "examples";
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json")
      files.push_back(entry.path());
  }
  return files;
}

TEST(ExampleScenes, TheMetalPreviewSceneIsThere) {
  const std::vector<std::filesystem::path> files = ExampleFiles();
  EXPECT_THAT(files,
              ::testing::Contains(std::filesystem::path(PALLETLAB_SOURCE_DIR) / "scenes" /
                                  "examples" / "metal_flange.json"));
}

TEST(ExampleScenes, EveryExampleParsesResolvesAndValidates) {
  for (const std::filesystem::path& file : ExampleFiles()) {
    SCOPED_TRACE(file.string());
    const Scene scene = ReadSceneFile(file);
    EXPECT_FALSE(scene.parts.empty());
    ResolveOptions options;
    options.base_folder = file.parent_path();
    const ResolvedScene resolved = ResolveScene(options, scene);
    EXPECT_THAT(FindSceneProblems(SceneValidationOptions{}, scene, resolved), ::testing::IsEmpty());
    // Writing and reading back gives the same scene (no field the format would drop).
    EXPECT_EQ(SceneToJson(SceneFromJson(SceneToJson(scene), file.string())), SceneToJson(scene));
  }
}

}  // namespace
}  // namespace palletlab::scenes
