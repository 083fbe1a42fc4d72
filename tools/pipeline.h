// The first half of the main job (DESIGN §1), shared by `palletlab run` and `palletlab
// experiment`: a dataset spec expanded into validated scenes and rendered into a BOP dataset
// with full ground truth. Rendering resumes, so a second call redoes only what is missing.
#pragma once

#include <filesystem>
#include <string>

namespace palletlab::tools {

struct GenerateRenderOptions {
  std::string spec = "thesis_protocol_quick";  // a built-in spec name or a spec file
  std::string out_dir;         // scenes go to OUT/scenes, the dataset to OUT/dataset
  std::string frames;          // "a:b"; empty = every frame
  int samples_per_pixel = 16;  // of the renderer, >= 1
};

// Generates, validates (throws std::runtime_error when any scene has a problem) and renders;
// prints one line per step to stdout and a progress bar on stderr. Returns OUT/dataset.
std::filesystem::path GenerateAndRender(const GenerateRenderOptions& options);

}  // namespace palletlab::tools
