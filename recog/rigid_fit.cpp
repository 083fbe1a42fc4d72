#include "recog/rigid_fit.h"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace palletlab::recog {

// Eigen::umeyama has no weights, and the matcher weights point pairs by their feature length, so
// the weighted Kabsch solution is written out here (a dozen lines of Eigen).
std::optional<RigidFitResult> FitRigidTransform(const std::vector<Eigen::Vector3d>& source_mm,
                                                const std::vector<Eigen::Vector3d>& target_mm,
                                                const std::vector<double>& weights) {
  if (source_mm.size() != target_mm.size() ||
      (!weights.empty() && weights.size() != source_mm.size())) {
    throw std::invalid_argument("FitRigidTransform: source, target and weights differ in size");
  }
  if (source_mm.size() < 3) return std::nullopt;
  const auto weight = [&](size_t i) { return weights.empty() ? 1.0 : weights[i]; };

  double total = 0.0;
  Eigen::Vector3d source_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < source_mm.size(); ++i) {
    if (!(weight(i) >= 0.0)) throw std::invalid_argument("FitRigidTransform: negative weight");
    total += weight(i);
    source_mean += weight(i) * source_mm[i];
    target_mean += weight(i) * target_mm[i];
  }
  if (!(total > 0.0)) return std::nullopt;
  source_mean /= total;
  target_mean /= total;

  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < source_mm.size(); ++i) {
    covariance +=
        weight(i) * (target_mm[i] - target_mean) * (source_mm[i] - source_mean).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Collinear (or coincident) source points leave a rotation about their line undetermined.
  const Eigen::Vector3d& sigma = svd.singularValues();
  if (sigma(1) <= 1e-12 * std::max(1.0, sigma(0))) return std::nullopt;

  Eigen::Matrix3d reflection_fix = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) reflection_fix(2, 2) = -1.0;
  RigidFitResult result;
  result.target_from_source.linear() = svd.matrixU() * reflection_fix * svd.matrixV().transpose();
  result.target_from_source.translation() =
      target_mean - result.target_from_source.linear() * source_mean;

  double sum_sq = 0.0;
  for (size_t i = 0; i < source_mm.size(); ++i) {
    sum_sq += weight(i) * (target_mm[i] - result.target_from_source * source_mm[i]).squaredNorm();
  }
  result.rms_residual_mm = std::sqrt(sum_sq / total);
  return result;
}

}  // namespace palletlab::recog
