#include "recog/symmetric_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace palletlab::recog {
namespace {

double RotationAngle(double trace) { return std::acos(std::clamp((trace - 1.0) / 2.0, -1.0, 1.0)); }

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d k;
  k << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return k;
}

}  // namespace

PoseDifference MinimalPoseDifference(const cad::SymmetryGroup& group,
                                     const Eigen::Isometry3d& a_cam_from_part,
                                     const Eigen::Isometry3d& b_cam_from_part) {
  PoseDifference best{std::numeric_limits<double>::infinity(),
                      std::numeric_limits<double>::infinity()};
  const auto consider = [&](const Eigen::Isometry3d& a_symmetric) {
    const Eigen::Matrix3d relative = a_symmetric.linear().transpose() * b_cam_from_part.linear();
    const PoseDifference difference{
        RotationAngle(relative.trace()),
        (a_symmetric.translation() - b_cam_from_part.translation()).norm()};
    if (difference.rotation_rad < best.rotation_rad - 1e-12 ||
        (difference.rotation_rad <= best.rotation_rad + 1e-12 &&
         difference.translation_mm < best.translation_mm)) {
      best = difference;
    }
  };
  for (const Eigen::Isometry3d& discrete : group.discrete) {
    const Eigen::Isometry3d a_discrete = a_cam_from_part * discrete;
    if (group.continuous.empty()) {
      consider(a_discrete);
      continue;
    }
    // Rotation R_θ about axis k (through offset o) maximising tr(R_θᵀ M), M = R_aᵀ R_b: with
    // R_θ = cos θ I + sin θ [k]× + (1 − cos θ) k kᵀ the trace is C + A cos θ + B sin θ.
    const cad::ContinuousSymmetry& axis = group.continuous.front();
    const Eigen::Vector3d k = axis.axis.normalized();
    const Eigen::Matrix3d m = a_discrete.linear().transpose() * b_cam_from_part.linear();
    const double c = k.dot(m * k);
    const double a = m.trace() - c;
    const double b = (Skew(k).transpose() * m).trace();
    const double theta = std::atan2(b, a);
    Eigen::Isometry3d about_axis = Eigen::Isometry3d::Identity();
    about_axis.linear() = Eigen::AngleAxisd(theta, k).toRotationMatrix();
    about_axis.translation() = axis.offset_mm - about_axis.linear() * axis.offset_mm;
    consider(a_discrete * about_axis);
  }
  return best;
}

std::ostream& operator<<(std::ostream& os, const PoseDifference& difference) {
  return os << "PoseDifference{" << difference.rotation_rad << " rad, " << difference.translation_mm
            << " mm}";
}

}  // namespace palletlab::recog
