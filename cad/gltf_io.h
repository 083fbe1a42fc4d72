// glTF 2.0 (.gltf and .glb) reading and writing through tinygltf, the only file that includes it
// (DESIGN §6: glTF goes to tinygltf, not assimp). Reading is confined: external buffers must be
// regular files inside the model's folder, under a size cap; images are never decoded. Writing
// stores the part's vertices in mm under one root node that scales them to metres and turns z-up
// into glTF's y-up, so every viewer shows the part at its true size and the bytes keep BOP's mm.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "cad/triangle_mesh.h"

namespace palletlab::cad {

struct GltfReadResult {
  // Triangles of every mesh instance in the scene, with node transforms applied. Coordinates are
  // in glTF scene units and frame (metres, +y up, by the glTF spec), NOT yet mm: `vertices_mm`
  // holds metres here; ImportMesh converts.
  TriangleMesh mesh;
  // What was skipped or noticed (non-triangle primitives, ignored images, refused paths, tinygltf
  // warnings), one line each.
  std::vector<std::string> notes;
};

// Reads the default scene (or the first, or every root node when there is no scene) of a .gltf or
// .glb file. `max_file_bytes` caps the model file and every external buffer; `max_triangles` caps
// the instanced total. Throws std::runtime_error "FILE: reason" for any malformed, truncated or
// unsupported file (e.g. Draco-compressed), or a buffer uri outside the model's folder.
GltfReadResult ReadGltf(const std::filesystem::path& file,
                        std::size_t max_file_bytes,
                        std::size_t max_triangles);

// Writes `mesh` (mm, z-up part frame) to `file`: binary GLB when the extension is .glb, otherwise
// JSON glTF with the buffer embedded as a data URI (one self-contained file). Vertex positions are
// float32 in mm; the single node carries matrix scale 0.001 × rotation (x, y, z) → (x, z, -y), so
// the scene is in metres, y-up, as the spec requires. ReadGltf + ImportMesh defaults give back mm,
// z-up. Written atomically (temporary file + rename). Throws std::invalid_argument for an empty
// mesh or bad indices, std::runtime_error naming the file when writing fails.
void WriteGltf(const TriangleMesh& mesh, const std::filesystem::path& file);

}  // namespace palletlab::cad
