// The difference of two poses of one part up to the part's symmetries (thesis §5.6.1, eq. 80–81):
// the matcher uses it to collapse hypotheses that are equal up to a rotation symmetry, and the
// recognize command to measure pose errors the way BOP does (minimised over the symmetries).
#pragma once

#include <Eigen/Geometry>
#include <ostream>

#include "cad/wireframe_model.h"

namespace palletlab::recog {

struct PoseDifference {
  double rotation_rad = 0.0;    // angle of the relative rotation
  double translation_mm = 0.0;  // distance of the part origins
};

// The smallest difference between `a_cam_from_part ∘ S` and `b_cam_from_part` over the
// symmetries S of `group`: every discrete symmetry, combined with any rotation about the first
// continuous axis when there is one (solved in closed form). The rotation angle is minimised
// first; the translation is that of the minimising symmetry.
PoseDifference MinimalPoseDifference(const cad::SymmetryGroup& group,
                                     const Eigen::Isometry3d& a_cam_from_part,
                                     const Eigen::Isometry3d& b_cam_from_part);

std::ostream& operator<<(std::ostream& os, const PoseDifference& difference);

}  // namespace palletlab::recog
