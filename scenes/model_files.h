// The models/ folder of a dataset (DESIGN §3.2): models_info.json in BOP's format (per obj_id: box
// min_x/y/z and size_x/y/z, diameter, symmetries_discrete without the identity as 4×4 row-major
// matrices with translation in mm, symmetries_continuous as axis/offset), obj_NNNNNN.ply (the
// mesh in mm, cad/ply_io.h, binary) and obj_NNNNNN.wire.json, our recognition model (thesis
// §5.2: lines and circles of the part, its symmetry group, name and material class).
//
// obj_NNNNNN.wire.json: {"obj_id", "name", "material", "vertices_mm": [[x, y, z], ...],
//   "edges": [{"start", "end", "seam"}], "circles": [{"centre_mm", "normal", "radius_mm"}],
//   "symmetries": {"discrete": [[16 numbers, 4×4 row-major, mm], ...] — the whole group, identity
//   first, as cad::SymmetryGroup holds it —, "continuous": [{"axis", "offset_mm"}]}}.
#pragma once

#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "cad/part.h"
#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"

namespace palletlab::scenes {

// One entry of models_info.json.
struct ModelInfo {
  double diameter_mm = 0.0;  // largest vertex distance (cad::Diameter)
  cad::AxisAlignedBox box;   // min_x/y/z and size_x/y/z
  // The group with the identity first (models_info.json stores it without).
  cad::SymmetryGroup symmetries;
};

// The models_info entry of a part, from its mesh and its wireframe's symmetry group.
ModelInfo ModelInfoOf(const cad::Part& part);

std::string ModelsInfoToJson(const std::map<int, ModelInfo>& infos);  // keyed by obj_id
// Strict; errors name `file` and the JSON path. Discrete symmetries must be rigid (|RRᵀ−I| ≤
// 1e-6, last row 0 0 0 1).
std::map<int, ModelInfo> ModelsInfoFromJson(const std::string& text, const std::string& file);

// obj_NNNNNN.wire.json text of a part (everything but the mesh), and its reader: the returned
// part has an empty mesh.
std::string WireframeFileToJson(const cad::Part& part);
cad::Part WireframeFileFromJson(const std::string& text, const std::string& file);

std::string ModelPlyName(int obj_id);   // "obj_000001.ply"
std::string ModelWireName(int obj_id);  // "obj_000001.wire.json"

// Writes models_info.json, the PLY and the wire.json of every part into `models_folder`
// (created when missing), each atomically. Throws std::invalid_argument for duplicate or
// non-positive obj_ids.
void WriteModelFiles(const std::vector<cad::Part>& parts,
                     const std::filesystem::path& models_folder);

// The parts listed in models_info.json, ordered by obj_id, each with its PLY mesh (float32
// coordinates, as stored) and its wire.json. Throws std::runtime_error naming the file.
std::vector<cad::Part> ReadModelFiles(const std::filesystem::path& models_folder);
std::map<int, ModelInfo> ReadModelsInfoFile(const std::filesystem::path& file);

std::ostream& operator<<(std::ostream& os, const ModelInfo& info);

}  // namespace palletlab::scenes
