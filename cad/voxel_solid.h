// Polycube solids: unions of equal axis-aligned cubes, for the Soma-cube pieces the thesis learns
// models of (§7.6: seven pieces of 28.5 mm cubes; the L-object is 85 × 57 × 29 mm). The mesh is
// the union's boundary on the cube lattice; the features are its crease edges merged into maximal
// straight edges, and the symmetry group is found exactly among the 24 rotations of the cube.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <vector>

#include "cad/tessellation.h"

namespace palletlab::cad {

struct VoxelSolidOptions {
  // Occupied cells; cell (i, j, k) spans [i, i+1] × [j, j+1] × [k, k+1] cube edges. No repeats;
  // cells must be face-connected and no two may share only an edge (the boundary would not be a
  // 2-manifold).
  std::vector<Eigen::Vector3i> cells{};
  // Cube edge length, mm (thesis §7.6: 28.5).
  double cell_size_mm = 28.5;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// The solid in its lattice frame (cell (0,0,0) at [0, size]³). Every boundary unit square is two
// triangles on lattice vertices, so the mesh has no T-junctions. Straight edges: every lattice
// edge where the boundary turns (one or three of its four cells occupied), merged through points
// where nothing else meets. Discrete symmetries: all rotations of the cube group mapping the cells
// onto themselves about the bounding-box centre (identity first); no circles, seams or continuous
// symmetries.
GeneratedSolid BuildVoxelSolid(const VoxelSolidOptions& options);

}  // namespace palletlab::cad
