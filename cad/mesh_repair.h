// Cleaning and validation of triangle meshes read from untrusted files (DESIGN §6): the renderer
// (Embree drops degenerate triangles silently) and the feature extractor (thesis §7.2.2) need
// finite, non-degenerate, indexed triangles. Every change is counted and described, so the loader
// can report what it did; non-manifold and open edges are detected and reported, not repaired.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <string>
#include <vector>

#include "cad/triangle_mesh.h"

namespace palletlab::cad {

struct MeshRepairOptions {
  // Vertices closer than this are merged into one (grid snapping of this cell size); 0 merges
  // only vertices with bit-identical coordinates. mm.
  double merge_tolerance_mm = 0.0;
  // A triangle is degenerate (dropped) when twice its area is at most this fraction of its
  // longest edge squared, i.e. its height is below ~this × its length. Catches zero-area
  // triangles and slivers that are zero area up to rounding.
  double degenerate_relative_area = 1e-12;
  // Vertices no triangle uses are removed (their count is reported).
  bool remove_unused_vertices = true;
  void Check() const;
};

struct MeshEdgeReport {
  // Undirected edges used by exactly one triangle (holes, open borders).
  int boundary_edges = 0;
  // Undirected edges used by three or more triangles.
  int non_manifold_edges = 0;
  // Edges used by two triangles that traverse it in the same direction (inconsistent winding).
  int inconsistently_wound_edges = 0;
  bool IsClosedManifold() const {
    return boundary_edges == 0 && non_manifold_edges == 0 && inconsistently_wound_edges == 0;
  }
};

struct MeshRepairResult {
  TriangleMesh mesh;
  // Vertices removed because they coincided with an earlier one.
  int merged_vertices = 0;
  // Vertices removed because no triangle used them.
  int unused_vertices = 0;
  // Triangles dropped: an index outside [0, vertex count).
  int out_of_range_triangles = 0;
  // Triangles dropped: a vertex with a NaN or infinite coordinate.
  int non_finite_triangles = 0;
  // Triangles dropped: repeated vertex (after merging) or zero area.
  int degenerate_triangles = 0;
  // Edge topology of the repaired mesh.
  MeshEdgeReport edges;
  // One human-readable line per change made or problem found, empty for a clean mesh.
  std::vector<std::string> repairs;
  int DroppedTriangles() const {
    return out_of_range_triangles + non_finite_triangles + degenerate_triangles;
  }
};

// Merges duplicate vertices, drops out-of-range, non-finite and degenerate triangles, removes
// unused vertices and analyses the edges. Vertex coordinates keep their unit (mm).
MeshRepairResult RepairMesh(const MeshRepairOptions& options, const TriangleMesh& mesh);

// Counts boundary, non-manifold and inconsistently wound edges. Indices must be in range.
MeshEdgeReport AnalyseEdges(const TriangleMesh& mesh);

std::ostream& operator<<(std::ostream& os, const MeshEdgeReport& report);
std::ostream& operator<<(std::ostream& os, const MeshRepairResult& result);

}  // namespace palletlab::cad
