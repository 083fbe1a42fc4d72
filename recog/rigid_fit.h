// Least-squares rigid transform from point pairs (thesis §5.4.3): the rotation and translation
// that map model points onto observed points with the smallest sum of squared distances. The
// matcher uses it to turn a pair of matched features into a pose hypothesis and to refine a
// hypothesis from all of its matched point pairs.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

namespace palletlab::recog {

struct RigidFitResult {
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();
  double rms_residual_mm = 0.0;  // root mean square distance after the fit
};

// Fits target_from_source minimising Σ w_i |target_i − T source_i|² (Umeyama's closed form, no
// scale). `weights` may be empty (all 1). Returns nothing when fewer than three pairs are given
// or the source points are collinear, where the rotation is not determined.
// Throws std::invalid_argument when the sizes disagree or a weight is negative.
std::optional<RigidFitResult> FitRigidTransform(const std::vector<Eigen::Vector3d>& source_mm,
                                                const std::vector<Eigen::Vector3d>& target_mm,
                                                const std::vector<double>& weights = {});

}  // namespace palletlab::recog
