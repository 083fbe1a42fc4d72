// Importing part meshes from any file assimp reads (STL, OBJ, OFF, 3MF, ...), glTF/GLB through
// tinygltf and PLY through our own reader, treating every file as untrusted (DESIGN §6): formats
// are routed and pre-checked from their bytes, assimp's file access is confined to the model's
// folder, loading runs in a child process with CPU and memory limits, and the mesh is cleaned
// (mesh_repair.h). Units and up axis are explicit options, and the result says what was done.
#pragma once

#include <cstddef>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "cad/mesh_repair.h"
#include "cad/triangle_mesh.h"

namespace palletlab::cad {

// Length unit of the numbers in a mesh file.
enum class LengthUnit { kFileDefault, kMillimetre, kCentimetre, kMetre, kInch };

// Which file axis points up; the imported mesh always has +z up (DESIGN §2).
enum class UpAxis { kFileDefault, kZ, kY };

struct MeshImportOptions {
  // Unit of the file's coordinates. kFileDefault: metres for glTF (its spec), millimetres for
  // every other format (STL, OBJ, PLY, OFF carry no unit; the assumption is reported).
  LengthUnit units = LengthUnit::kFileDefault;
  // Extra factor applied after the unit conversion (e.g. 0.5 for a half-scale model).
  double scale = 1.0;
  // File axis that points up. kFileDefault: +y for glTF (its spec), +z otherwise. A +y-up file is
  // turned by +90° about x: (x, y, z) → (x, -z, y).
  UpAxis up_axis = UpAxis::kFileDefault;
  // Load in a child process with the limits below, so a hang or crash in a third-party importer
  // becomes an error naming the file instead of taking the caller down.
  bool isolate = true;
  // CPU seconds the child may use (RLIMIT_CPU).
  int cpu_limit_s = 30;
  // Address space of the child, MB (RLIMIT_AS; not set in sanitizer builds, which reserve TBs).
  int memory_limit_mb = 4096;
  // Wall-clock time the parent waits for the child before killing it, s.
  double timeout_s = 60.0;
  // Largest and smallest bounding-box extent accepted after unit conversion, mm; outside this the
  // units are almost certainly wrong and the import fails.
  double max_size_mm = 10000.0;
  double min_size_mm = 0.01;
  // Largest model file (and glTF external buffer, OBJ material file) read, bytes.
  std::size_t max_file_bytes = std::size_t{1} << 29;
  // Largest number of triangles accepted.
  std::size_t max_triangles = std::size_t{1} << 25;
  // Cleaning applied after loading.
  MeshRepairOptions repair = {};
  void Check() const;
};

struct MeshImportResult {
  // The cleaned mesh: mm, +z up.
  TriangleMesh mesh;
  // Who read the file: "assimp:stl", "assimp:obj", ..., "tinygltf", "palletlab:ply".
  std::string importer;
  // Scale applied to the file's coordinates (unit conversion × MeshImportOptions::scale).
  double mm_per_file_unit = 1.0;
  // The up axis the file was taken to have.
  UpAxis file_up_axis = UpAxis::kZ;
  // What the loader did and noticed: units, axis, importer warnings, refused paths.
  std::vector<std::string> notes;
  // Changes made by cleaning and problems found (MeshRepairResult::repairs).
  std::vector<std::string> repairs;
  int dropped_triangles = 0;
  int merged_vertices = 0;
  MeshEdgeReport edges;
};

// Imports `file`. Throws std::runtime_error "FILE: reason" for a missing, empty, oversized,
// malformed, truncated or absurdly sized file, an importer that crashed, ran out of memory or time,
// or a mesh with no triangle left after cleaning; std::invalid_argument for bad options. Repairs
// are logged (spdlog warn) and listed in the result.
MeshImportResult ImportMesh(const MeshImportOptions& options, const std::filesystem::path& file);

// The assimp library's own version at run time, e.g. "5.2.5 (revision 0)".
std::string AssimpVersion();

std::ostream& operator<<(std::ostream& os, LengthUnit unit);
std::ostream& operator<<(std::ostream& os, UpAxis axis);
std::ostream& operator<<(std::ostream& os, const MeshImportResult& result);

}  // namespace palletlab::cad
