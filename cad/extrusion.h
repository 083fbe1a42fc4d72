// Prismatic solids (thesis §3.2: "prismatic primitives"): a planar section — a polygon or circle
// with polygonal and circular holes — extruded along z, with its exact features (thesis §5.2):
// every polygon corner gives a vertical crease edge and two cap edges per side, every circle two
// circular creases. No seams: an extrusion with a circle is not a solid of revolution unless it is
// a plain cylinder or tube, which the catalogue builds with cad/revolution.h instead.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <vector>

#include "cad/tessellation.h"

namespace palletlab::cad {

// One boundary loop of a section in the xy-plane: a polygon when `polygon_mm` is non-empty,
// otherwise a circle. A circle is tessellated with its first vertex at azimuth 0 (+x from its
// centre), so rotations by multiples of 30° about any circle centre keep the vertex set.
struct SectionLoop {
  // Corners of a simple polygon, any orientation, no repeated or collinear consecutive corners.
  std::vector<Eigen::Vector2d> polygon_mm{};
  // Circle centre, mm (circle only).
  Eigen::Vector2d centre_mm = Eigen::Vector2d::Zero();
  // Circle radius, mm (> 0 for a circle, ignored for a polygon).
  double radius_mm = 0.0;

  bool IsCircle() const { return polygon_mm.empty(); }
};

struct ExtrusionOptions {
  // Outer boundary of the section.
  SectionLoop outer;
  // Holes through the whole height; strictly inside `outer`, not touching each other.
  std::vector<SectionLoop> holes{};
  // The section is extruded from z = 0 to z = height_mm.
  double height_mm = 10.0;
  // Tessellation of circles (cad/tessellation.h).
  double max_sagitta_mm = 0.05;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// The extruded solid in its own frame (section in the xy-plane, z from 0 to height). The symmetry
// group holds only the identity: the caller knows the section's symmetries and sets them.
GeneratedSolid Extrude(const ExtrusionOptions& options);

// Exact area of a loop (polygon by the shoelace formula, circle πr²), mm², positive.
double SectionLoopArea(const SectionLoop& loop);

std::ostream& operator<<(std::ostream& os, const SectionLoop& loop);

}  // namespace palletlab::cad
