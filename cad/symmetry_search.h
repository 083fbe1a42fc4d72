// The rotation symmetries of a wireframe model, found by matching the model to itself with strict
// tolerances (thesis §5.6.2), so that the matcher can drop hypotheses that differ only by a
// symmetry (§5.6.1). Solids of revolution get a continuous axis plus the discrete symmetries that
// remain (the end-for-end flip), as BOP's symmetries_continuous / symmetries_discrete.
#pragma once

#include <ostream>

#include "cad/wireframe_model.h"

namespace palletlab::cad {

struct SymmetrySearchOptions {
  // A feature maps onto another when its end points (line) or centre and radius (circle) land
  // within this distance, mm. Strict: only real symmetries, not approximate ones (thesis §5.6.2).
  double distance_tolerance_mm = 0.05;
  // Circle normals and axes agree within this angle, deg; also the angle below which two
  // symmetries are the same one.
  double angle_tolerance_deg = 0.5;

  // Throws std::invalid_argument naming the field when an option is out of range.
  void Check() const;
};

// All proper rigid motions (part_from_part) that map every non-seam line of `model` onto a
// non-seam line and every circle onto a circle of the same radius, within the tolerances. Seam
// edges do not count. When every circle lies on one axis and every line lies on it too, the
// result holds that continuous axis, and `discrete` the identity plus the end-for-end flip if one
// exists. Otherwise `discrete` is the finite group, the identity first, each element once, closed
// under composition. `model.symmetries` is ignored. Points and poses in the model's frame, mm.
SymmetryGroup FindSymmetries(const SymmetrySearchOptions& options, const WireframeModel& model);

// True when the two groups hold the same symmetries regardless of order: same continuous axes
// (direction up to sign, same line), and a one-to-one match of the discrete elements within
// `max_angle_rad` and `max_distance_mm` (translation); with a continuous axis, discrete elements
// are compared modulo rotations about it.
bool AreEquivalent(const SymmetryGroup& a,
                   const SymmetryGroup& b,
                   double max_angle_rad,
                   double max_distance_mm);

std::ostream& operator<<(std::ostream& os, const SymmetryGroup& group);

}  // namespace palletlab::cad
