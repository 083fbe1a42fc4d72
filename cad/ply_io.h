// PLY reading and writing of our own (no assimp: its PLY importer loops forever on crafted files,
// DESIGN §6). Writes BOP-style models (DESIGN §3.2: models/obj_NNNNNN.ply, mm): `vertex` with
// float x y z nx ny nz, `face` with `list uchar int vertex_indices`. Reads ASCII and binary PLY of
// either endianness with any extra elements and properties, bounded by the file size.
#pragma once

#include <cstddef>
#include <filesystem>
#include <ostream>

#include "cad/triangle_mesh.h"

namespace palletlab::cad {

enum class PlyFormat { kAscii, kBinaryLittleEndian };

// Writes `mesh` (mm) to `file` atomically (temporary file + rename). Positions and area-weighted
// vertex normals are stored as float32 (BOP convention), so coordinates keep ~7 significant
// digits. Throws std::runtime_error naming the file.
void WritePly(const TriangleMesh& mesh, const std::filesystem::path& file, PlyFormat format);

// Reads the `vertex` x y z and `face` vertex_indices (or vertex_index) of a PLY file; polygons are
// fan-triangulated. The coordinates are returned as stored (no unit conversion). Indices are not
// range-checked here (RepairMesh does that). Throws std::runtime_error "FILE: reason" for a
// missing, oversized (> max_file_bytes), malformed or truncated file.
TriangleMesh ReadPly(const std::filesystem::path& file,
                     std::size_t max_file_bytes = std::size_t{1} << 31);

std::ostream& operator<<(std::ostream& os, PlyFormat format);

}  // namespace palletlab::cad
