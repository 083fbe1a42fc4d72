// Solids of revolution (thesis §3.2: "cylindrical primitives"): a closed polygonal profile in the
// (r, z) half-plane revolved about the z-axis. Every profile corner off the axis is a circular
// crease; each cylindrical or conical face carries one seam at azimuth 0, as a CAD system inserts
// (thesis §5.6.2, Fig. 5-10), so that the model's own symmetry group is finite. The physical
// symmetry group is continuous about z, plus the end-for-end flip when the profile is symmetric.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <vector>

#include "cad/tessellation.h"

namespace palletlab::cad {

struct RevolutionOptions {
  // Closed profile as (r, z) corners in mm, either orientation, r ≥ 0, no repeated or collinear
  // consecutive corners, not self-intersecting. Consecutive corners on the axis (r = 0) bound a
  // stretch of the axis; a single corner on the axis is the apex of a cone or the centre of a
  // disc.
  std::vector<Eigen::Vector2d> profile_rz_mm{};
  // Tessellation (cad/tessellation.h); one segment count, that of the largest radius, serves every
  // ring so that neighbouring faces share their vertices.
  double max_sagitta_mm = 0.05;
  // Insert one seam edge per cylindrical or conical face at azimuth 0 (+x).
  bool seams = true;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// The revolved solid in its own frame (axis = z, profile z values kept). Symmetries: continuous
// about the z-axis through the origin; the discrete list holds the identity and, when the profile
// is symmetric about its mid-height, the rotation by π about the x-axis through that height.
GeneratedSolid Revolve(const RevolutionOptions& options);

// Segment count Revolve uses for `options` (that of the largest radius).
int RevolutionSegments(const RevolutionOptions& options);

}  // namespace palletlab::cad
