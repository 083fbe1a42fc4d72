#include "recog/table_snap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace palletlab::recog {
namespace {

// A frame on the table: z along the table normal (up), origin the foot of the camera centre on
// the plane, x and y any orthonormal pair in it. Left camera frame, mm.
Eigen::Isometry3d CamFromTable(const TablePlane& table_in_cam) {
  const Eigen::Vector3d up = table_in_cam.normal();
  // The camera axis least aligned with the normal, made perpendicular to it.
  Eigen::Vector3d seed = Eigen::Vector3d::Unit(0);
  for (int axis = 1; axis < 3; ++axis) {
    if (std::abs(up[axis]) < std::abs(seed.dot(up))) seed = Eigen::Vector3d::Unit(axis);
  }
  const Eigen::Vector3d x = (seed - seed.dot(up) * up).normalized();
  Eigen::Isometry3d cam_from_table = Eigen::Isometry3d::Identity();
  cam_from_table.linear() << x, up.cross(x), up;
  cam_from_table.translation() = table_in_cam.projection(Eigen::Vector3d::Zero());
  return cam_from_table;
}

// The plane with a unit normal, so that distances to it are in mm whatever normal it was
// given with (TableInCamera's is unit already).
TablePlane WithUnitNormal(const TablePlane& plane) {
  const double length = plane.normal().norm();
  if (!(length > 0.0) || !std::isfinite(length)) {
    throw std::invalid_argument("table snap: the table plane has no direction (normal " +
                                std::to_string(length) + ")");
  }
  return TablePlane(plane.normal() / length, plane.offset() / length);
}

void CheckPairSizes(const std::vector<Eigen::Vector3d>& model_mm,
                    const std::vector<Eigen::Vector3d>& observed_mm,
                    const std::vector<double>& weights,
                    const char* function) {
  if (model_mm.size() != observed_mm.size() ||
      (!weights.empty() && weights.size() != model_mm.size())) {
    throw std::invalid_argument(std::string(function) +
                                ": model, observed and weights sizes disagree");
  }
}

// Weight i of `weights` (1 when empty), checked.
double WeightAt(const std::vector<double>& weights, size_t i, const char* function) {
  const double w = weights.empty() ? 1.0 : weights[i];
  if (!(w >= 0.0) || !std::isfinite(w)) {
    throw std::invalid_argument(std::string(function) + ": weight " + std::to_string(i) +
                                " is negative or not finite (" + std::to_string(w) + ")");
  }
  return w;
}

}  // namespace

void TableSnapOptions::Check() const {
  if (!(max_tilt_rad >= 0.0 && max_tilt_rad < 0.5)) {
    throw std::invalid_argument("TableSnapOptions.max_tilt_rad must be in [0, 0.5), got " +
                                std::to_string(max_tilt_rad));
  }
  if (!(max_height_mm >= 0.0 && std::isfinite(max_height_mm))) {
    throw std::invalid_argument("TableSnapOptions.max_height_mm must be finite and >= 0, got " +
                                std::to_string(max_height_mm));
  }
  if (!(max_rms_increase_mm >= 0.0 && std::isfinite(max_rms_increase_mm))) {
    throw std::invalid_argument(
        "TableSnapOptions.max_rms_increase_mm must be finite and >= 0, got " +
        std::to_string(max_rms_increase_mm));
  }
  if (!(min_resting_support_fraction >= 0.0 && min_resting_support_fraction <= 1.0)) {
    throw std::invalid_argument(
        "TableSnapOptions.min_resting_support_fraction must be in [0, 1], got " +
        std::to_string(min_resting_support_fraction));
  }
}

std::optional<StablePoseMatch> NearestStablePose(
    const TableSnapOptions& options,
    const std::vector<cad::StablePose>& poses,
    const TablePlane& table_in_cam,
    const Eigen::Isometry3d& cam_from_part,
    const std::optional<cad::ContinuousSymmetry>& symmetry_in) {
  options.Check();
  if (options.max_tilt_rad <= 0.0) return std::nullopt;
  const TablePlane table = WithUnitNormal(table_in_cam);
  std::optional<cad::ContinuousSymmetry> symmetry = symmetry_in;
  if (symmetry) {
    if (!(symmetry->axis.norm() > 0.0) || !symmetry->axis.allFinite()) {
      throw std::invalid_argument("NearestStablePose: the symmetry axis has no direction");
    }
    symmetry->axis.normalize();
  }
  const Eigen::Vector3d up_in_part = cam_from_part.linear().transpose() * table.normal();
  std::optional<StablePoseMatch> nearest;
  double nearest_cosine = std::cos(options.max_tilt_rad);
  for (size_t i = 0; i < poses.size(); ++i) {
    const cad::StablePose& pose = poses[i];
    if (pose.contact_polygon_mm.empty()) continue;
    // The resting face's outward normal points down when the part rests on it.
    const Eigen::Vector3d rest_up = -pose.face_normal_in_part;
    Eigen::Isometry3d part_from_turned = Eigen::Isometry3d::Identity();
    if (symmetry) {
      // The turn about the axis that brings the table normal's azimuth to the rest up's: then
      // turned_from_part · up = R(−φ) up has the azimuth of rest_up.
      const Eigen::Vector3d& axis = symmetry->axis;
      const Eigen::Vector3d up_across = up_in_part - up_in_part.dot(axis) * axis;
      const Eigen::Vector3d rest_across = rest_up - rest_up.dot(axis) * axis;
      if (up_across.norm() > 1e-9 && rest_across.norm() > 1e-9) {
        const double turn =
            std::atan2(rest_across.cross(up_across).dot(axis), rest_across.dot(up_across));
        part_from_turned = Eigen::Translation3d(symmetry->offset_mm) *
                           Eigen::AngleAxisd(turn, axis) *
                           Eigen::Translation3d(-symmetry->offset_mm);
      }
    }
    const double cosine = rest_up.dot(part_from_turned.linear().transpose() * up_in_part);
    if (cosine < nearest_cosine) continue;
    // The resting face's height above the table at this pose: the mean of its corners'.
    double height = 0.0;
    const Eigen::Isometry3d cam_from_rest =
        cam_from_part * part_from_turned * pose.rest_from_part.inverse();
    for (const Eigen::Vector3d& corner : pose.contact_polygon_mm) {
      height += table.signedDistance(cam_from_rest * corner);
    }
    height /= static_cast<double>(pose.contact_polygon_mm.size());
    if (std::abs(height) > options.max_height_mm) continue;
    nearest = StablePoseMatch{static_cast<int>(i), part_from_turned};
    nearest_cosine = cosine;
  }
  return nearest;
}

std::optional<TableSnapResult> FitOnTable(const cad::StablePose& pose,
                                          const TablePlane& table_in_cam,
                                          const std::vector<Eigen::Vector3d>& model_mm,
                                          const std::vector<Eigen::Vector3d>& observed_mm,
                                          const std::vector<double>& weights) {
  CheckPairSizes(model_mm, observed_mm, weights, "FitOnTable");
  const Eigen::Isometry3d cam_from_table = CamFromTable(WithUnitNormal(table_in_cam));
  const Eigen::Isometry3d table_from_cam = cam_from_table.inverse();
  // The pairs' components in the table plane: model points resting on the table (rest frame,
  // whose z = 0 is the table), observed points in the table frame.
  double total = 0.0;
  Eigen::Vector2d model_centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d observed_centre = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> model(model_mm.size()), observed(model_mm.size());
  int weighted = 0;
  for (size_t i = 0; i < model_mm.size(); ++i) {
    const double w = WeightAt(weights, i, "FitOnTable");
    model[i] = (pose.rest_from_part * model_mm[i]).head<2>();
    observed[i] = (table_from_cam * observed_mm[i]).head<2>();
    if (w > 0.0) ++weighted;
    total += w;
    model_centre += w * model[i];
    observed_centre += w * observed[i];
  }
  if (weighted < 2 || !(total > 0.0)) return std::nullopt;
  model_centre /= total;
  observed_centre /= total;
  // Weighted 2-D Procrustes: the yaw maximising Σ w (R a)·b of the centred points.
  double dot = 0.0, cross = 0.0, spread = 0.0, observed_spread = 0.0;
  for (size_t i = 0; i < model.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Eigen::Vector2d a = model[i] - model_centre;
    const Eigen::Vector2d b = observed[i] - observed_centre;
    dot += w * a.dot(b);
    cross += w * (a.x() * b.y() - a.y() * b.x());
    spread += w * a.squaredNorm();
    observed_spread += w * b.squaredNorm();
  }
  // Model or observed points all in one place across the table: the yaw is not determined.
  if (!(spread > 1e-12 * total) || !(observed_spread > 1e-12 * total)) return std::nullopt;
  const double yaw = std::atan2(cross, dot);
  const Eigen::Rotation2Dd turn(yaw);
  const Eigen::Vector2d shift = observed_centre - turn * model_centre;
  Eigen::Isometry3d table_from_rest = Eigen::Isometry3d::Identity();
  table_from_rest.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  table_from_rest.translation() << shift, 0.0;

  TableSnapResult result;
  result.cam_from_part = cam_from_table * table_from_rest * pose.rest_from_part;
  result.rms_residual_mm =
      WeightedRmsResidual(result.cam_from_part, model_mm, observed_mm, weights);
  return result;
}

double WeightedRmsResidual(const Eigen::Isometry3d& cam_from_part,
                           const std::vector<Eigen::Vector3d>& model_mm,
                           const std::vector<Eigen::Vector3d>& observed_mm,
                           const std::vector<double>& weights) {
  CheckPairSizes(model_mm, observed_mm, weights, "WeightedRmsResidual");
  double total = 0.0, sum = 0.0;
  for (size_t i = 0; i < model_mm.size(); ++i) {
    const double w = WeightAt(weights, i, "WeightedRmsResidual");
    total += w;
    sum += w * (observed_mm[i] - cam_from_part * model_mm[i]).squaredNorm();
  }
  return total > 0.0 ? std::sqrt(sum / total) : 0.0;
}

std::ostream& operator<<(std::ostream& os, const TableSnapOptions& options) {
  return os << "TableSnapOptions{max_tilt=" << options.max_tilt_rad
            << " rad, max_height=" << options.max_height_mm
            << " mm, max_rms_increase=" << options.max_rms_increase_mm
            << " mm, min_resting_support=" << options.min_resting_support_fraction << "}";
}

std::ostream& operator<<(std::ostream& os, const TableSnapResult& result) {
  const Eigen::Vector3d t = result.cam_from_part.translation();
  const Eigen::AngleAxisd rotation(result.cam_from_part.rotation());
  return os << "TableSnapResult{stable_pose=" << result.stable_pose << ", t=(" << t.x() << ", "
            << t.y() << ", " << t.z() << ") mm, rotation " << rotation.angle()
            << " rad, rms=" << result.rms_residual_mm << " mm}";
}

std::ostream& operator<<(std::ostream& os, const StablePoseMatch& match) {
  const Eigen::AngleAxisd turn(match.part_from_turned.rotation());
  return os << "StablePoseMatch{stable_pose=" << match.stable_pose << ", turned " << turn.angle()
            << " rad}";
}

}  // namespace palletlab::recog
