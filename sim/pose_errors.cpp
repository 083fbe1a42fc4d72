#include "sim/pose_errors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace palletlab::sim {
namespace {

// x ↦ offset + R(axis, angle)(x − offset): the continuous symmetry at one angle.
Eigen::Isometry3d ContinuousAt(const cad::ContinuousSymmetry& symmetry, double angle_rad) {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.linear() = Eigen::AngleAxisd(angle_rad, symmetry.axis.normalized()).toRotationMatrix();
  transform.translation() = symmetry.offset_mm - transform.linear() * symmetry.offset_mm;
  return transform;
}

// Cosine-free angle of a rotation from its trace, clamped against rounding.
double AngleFromTrace(double trace) {
  return std::acos(std::clamp((trace - 1.0) / 2.0, -1.0, 1.0));
}

}  // namespace

void PoseErrorOptions::Check() const {
  if (!(continuous_step_deg > 0.0 && continuous_step_deg <= 45.0))
    throw std::invalid_argument("PoseErrorOptions::continuous_step_deg must be in (0, 45]");
}

PoseErrorModel MakePoseErrorModel(const PoseErrorOptions& options,
                                  const cad::TriangleMesh& mesh,
                                  double diameter_mm,
                                  const cad::SymmetryGroup& symmetries) {
  options.Check();
  if (mesh.vertices_mm.empty())
    throw std::invalid_argument("MakePoseErrorModel: the mesh has no vertices");
  if (!(diameter_mm > 0.0))
    throw std::invalid_argument("MakePoseErrorModel: diameter_mm must be positive");
  PoseErrorModel model;
  model.points_mm = mesh.vertices_mm;
  model.diameter_mm = diameter_mm;
  model.symmetries = symmetries;
  if (model.symmetries.discrete.empty())
    model.symmetries.discrete.push_back(Eigen::Isometry3d::Identity());
  const int steps = symmetries.continuous.empty()
                        ? 1
                        : static_cast<int>(std::ceil(360.0 / options.continuous_step_deg - 1e-9));
  for (const Eigen::Isometry3d& discrete : model.symmetries.discrete) {
    for (int k = 0; k < steps; ++k) {
      // Only the first continuous axis is sampled; a second one (a sphere) is rare in parts.
      model.sampled_symmetries.push_back(
          symmetries.continuous.empty()
              ? discrete
              : discrete * ContinuousAt(symmetries.continuous.front(),
                                        2.0 * std::numbers::pi * k / steps));
    }
  }
  return model;
}

double RotationAngle(const Eigen::Matrix3d& rotation) { return AngleFromTrace(rotation.trace()); }

RotationTranslationError SymmetricPoseError(const PoseErrorModel& model,
                                            const Eigen::Isometry3d& cam_from_est,
                                            const Eigen::Isometry3d& cam_from_gt) {
  RotationTranslationError best;
  best.rotation_deg = std::numeric_limits<double>::infinity();
  best.translation_mm = std::numeric_limits<double>::infinity();
  const std::vector<cad::ContinuousSymmetry>& continuous = model.symmetries.continuous;
  for (const Eigen::Isometry3d& discrete : model.symmetries.discrete) {
    Eigen::Isometry3d symmetry = discrete;
    if (continuous.size() >= 2) {
      // Two axes span every rotation: turn the truth onto the estimate about the first offset.
      const Eigen::Matrix3d rotation =
          (cam_from_gt.linear() * discrete.linear()).transpose() * cam_from_est.linear();
      Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
      turn.linear() = rotation;
      turn.translation() = continuous.front().offset_mm - rotation * continuous.front().offset_mm;
      symmetry = discrete * turn;
    } else if (continuous.size() == 1) {
      // trace(R_estᵀ R_gt D Rot(a, θ)) = aᵀQa + cos θ (tr Q − aᵀQa) + sin θ · s with
      // Q = (R_estᵀ R_gt D)ᵀ: maximised in closed form at θ = atan2(s, tr Q − aᵀQa).
      const Eigen::Vector3d a = continuous.front().axis.normalized();
      const Eigen::Matrix3d q =
          (cam_from_est.linear().transpose() * cam_from_gt.linear() * discrete.linear())
              .transpose();
      const double axial = a.dot(q * a);
      const double s =
          a.x() * (q(2, 1) - q(1, 2)) + a.y() * (q(0, 2) - q(2, 0)) + a.z() * (q(1, 0) - q(0, 1));
      symmetry = discrete * ContinuousAt(continuous.front(), std::atan2(s, q.trace() - axial));
    }
    const Eigen::Isometry3d cam_from_symmetric_gt = cam_from_gt * symmetry;
    const double rotation_deg =
        RotationAngle(cam_from_est.linear().transpose() * cam_from_symmetric_gt.linear()) * 180.0 /
        std::numbers::pi;
    const double translation_mm =
        (cam_from_est.translation() - cam_from_symmetric_gt.translation()).norm();
    // Rotation errors that agree to 1e-6° are ties, decided by the translation.
    if (rotation_deg < best.rotation_deg - 1e-6 ||
        (rotation_deg < best.rotation_deg + 1e-6 && translation_mm < best.translation_mm)) {
      best.rotation_deg = rotation_deg;
      best.translation_mm = translation_mm;
      best.symmetry = symmetry;
    }
  }
  return best;
}

double AddError(const PoseErrorModel& model,
                const Eigen::Isometry3d& cam_from_est,
                const Eigen::Isometry3d& cam_from_gt) {
  const Eigen::Isometry3d gt_from_est = cam_from_gt.inverse() * cam_from_est;
  double sum = 0.0;
  for (const Eigen::Vector3d& point : model.points_mm) sum += (gt_from_est * point - point).norm();
  return sum / static_cast<double>(model.points_mm.size());
}

double AddSError(const PoseErrorModel& model,
                 const Eigen::Isometry3d& cam_from_est,
                 const Eigen::Isometry3d& cam_from_gt) {
  // Exhaustive nearest neighbours, hand-written: exact (an approximate FLANN search would bias
  // the error upwards) and fast enough for part meshes of a few thousand vertices.
  const Eigen::Isometry3d gt_from_est = cam_from_gt.inverse() * cam_from_est;
  double sum = 0.0;
  for (const Eigen::Vector3d& point : model.points_mm) {
    const Eigen::Vector3d moved = gt_from_est * point;
    double closest_sq = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& other : model.points_mm)
      closest_sq = std::min(closest_sq, (moved - other).squaredNorm());
    sum += std::sqrt(closest_sq);
  }
  return sum / static_cast<double>(model.points_mm.size());
}

double MssdError(const PoseErrorModel& model,
                 const Eigen::Isometry3d& cam_from_est,
                 const Eigen::Isometry3d& cam_from_gt) {
  // In the ground truth's frame: |gt⁻¹·est·x − S·x| is the same distance.
  const Eigen::Isometry3d gt_from_est = cam_from_gt.inverse() * cam_from_est;
  std::vector<Eigen::Vector3d> moved(model.points_mm.size());
  for (size_t i = 0; i < moved.size(); ++i) moved[i] = gt_from_est * model.points_mm[i];
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Isometry3d& symmetry : model.sampled_symmetries) {
    double worst_sq = 0.0;
    for (size_t i = 0; i < moved.size() && worst_sq < best * best; ++i)
      worst_sq = std::max(worst_sq, (moved[i] - symmetry * model.points_mm[i]).squaredNorm());
    best = std::min(best, std::sqrt(worst_sq));
  }
  return best;
}

double MspdError(const PoseErrorModel& model,
                 const Eigen::Matrix3d& cam_K,
                 const Eigen::Isometry3d& cam_from_est,
                 const Eigen::Isometry3d& cam_from_gt) {
  const double infinity = std::numeric_limits<double>::infinity();
  auto project = [&](const Eigen::Vector3d& point_in_cam) -> Eigen::Vector2d {
    if (!(point_in_cam.z() > 0.0)) return Eigen::Vector2d::Constant(infinity);
    const Eigen::Vector3d pixel = cam_K * point_in_cam;
    return pixel.head<2>() / pixel.z();
  };
  std::vector<Eigen::Vector2d> estimated(model.points_mm.size());
  for (size_t i = 0; i < estimated.size(); ++i)
    estimated[i] = project(cam_from_est * model.points_mm[i]);
  double best = infinity;
  for (const Eigen::Isometry3d& symmetry : model.sampled_symmetries) {
    const Eigen::Isometry3d cam_from_symmetric_gt = cam_from_gt * symmetry;
    double worst = 0.0;
    for (size_t i = 0; i < estimated.size() && worst < best; ++i) {
      const double distance =
          (estimated[i] - project(cam_from_symmetric_gt * model.points_mm[i])).norm();
      worst = std::isfinite(distance) ? std::max(worst, distance) : infinity;
    }
    best = std::min(best, worst);
  }
  return best;
}

std::ostream& operator<<(std::ostream& os, const PoseErrorOptions& options) {
  return os << "PoseErrorOptions{continuous_step_deg=" << options.continuous_step_deg << "}";
}

std::ostream& operator<<(std::ostream& os, const RotationTranslationError& error) {
  return os << "RotationTranslationError{rotation_deg=" << error.rotation_deg
            << ", translation_mm=" << error.translation_mm << "}";
}

}  // namespace palletlab::sim
