// What made a dataset, as dataset.json's generator_version says (scenes::DatasetInfo). A dataset
// resumes only into a generation of the same version, so frames rendered by an older renderer
// are never mixed with a newer one's under the same spec.
#pragma once

#include <string>

namespace palletlab::sim {

// Bump whenever a change alters what GenerateDataset writes for an unchanged spec and seed: the
// pixels, depth, masks or any truth file. The project's version alone does not say this: it
// changes with releases, not with each change to the renderer.
inline constexpr int kRendererRevision = 1;

// "palletlab 0.1.0, renderer revision 1": the project's version and kRendererRevision.
std::string GeneratorVersion();

}  // namespace palletlab::sim
