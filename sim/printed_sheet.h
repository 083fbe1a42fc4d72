// Printed sheets in the renderer (thesis §4.5.7, Tables 4-2 and 4-3: circles drawn with a drawing
// program and printed on a laser printer): a sheet is a thin box whose printed face is paper with
// dark disks. The pattern is analytic — a point-in-disk test in the sheet's own frame at every
// path vertex on the sheet — and antialiased by the renderer's sub-pixel samples. The geometry
// and the feature truth (the disks' 3-D circles) come from scenes::PrintedSheet.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <ostream>
#include <vector>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"
#include "scenes/material.h"
#include "scenes/scene.h"
#include "sim/materials.h"

namespace palletlab::sim {

// The ink of a sheet, in the sheet (object) frame: disks on the printed face z = 0.
struct PrintedPattern {
  scenes::Material ink;
  double thickness_mm = 0.1;
  std::vector<scenes::PrintedCircle> circles;

  // True when `point_in_sheet` lies on the printed face (above the sheet's mid-plane) inside a
  // disk (boundary included).
  bool InkAt(const Eigen::Vector3d& point_in_sheet) const;
};

// What the path tracer holds for a patterned object: the pattern, the world → sheet transform
// and the ink's BSDF (the object's own BSDF is the paper's).
struct PatternShading {
  PrintedPattern pattern;
  Eigen::Isometry3d sheet_from_world = Eigen::Isometry3d::Identity();
  Bsdf ink;

  // True when the world point is on ink.
  bool InkAtWorld(const Eigen::Vector3d& point_world) const {
    return pattern.InkAt(sheet_from_world * point_world);
  }
};

// The shading of an object with `pattern` placed at world_from_sheet. Throws
// std::invalid_argument when the ink material is invalid.
std::shared_ptr<const PatternShading> MakePatternShading(const PrintedPattern& pattern,
                                                         const Eigen::Isometry3d& world_from_sheet);

// The sheet's box in its own frame: x, y within ±size/2, z from −thickness to 0 (printed face).
cad::TriangleMesh PrintedSheetMesh(const scenes::PrintedSheet& sheet);

// The printed disks of `sheet` as 3-D circles in the world frame (centre on the printed face,
// normal out of it), in the sheet's order: the feature truth of the Table 4-2/4-3 experiment.
std::vector<cad::Circle3d> PrintedCirclesInWorld(const scenes::PrintedSheet& sheet);

std::ostream& operator<<(std::ostream& os, const PrintedPattern& pattern);

}  // namespace palletlab::sim
