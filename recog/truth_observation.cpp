#include "recog/truth_observation.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "recog/limb_truth.h"

namespace palletlab::recog {
namespace {

constexpr int kCirclePoints = 12;

Eigen::Isometry3d PoseOf(const scenes::GtPose& pose) {
  Eigen::Isometry3d cam_from_part = Eigen::Isometry3d::Identity();
  cam_from_part.linear() = pose.cam_R_m2c;
  cam_from_part.translation() = pose.cam_t_m2c_mm;
  return cam_from_part;
}

// Least-squares circle through points: plane by the smallest principal axis, then the algebraic
// (Kåsa) circle fit in that plane.
cad::Circle3d FitCircle(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  const Eigen::Vector3d normal = solver.eigenvectors().col(0);
  const Eigen::Vector3d u = solver.eigenvectors().col(2);
  const Eigen::Vector3d w = normal.cross(u);
  Eigen::MatrixXd a(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const double x = (points[i] - mean).dot(u);
    const double y = (points[i] - mean).dot(w);
    a.row(static_cast<Eigen::Index>(i)) << 2.0 * x, 2.0 * y, 1.0;
    b(static_cast<Eigen::Index>(i)) = x * x + y * y;
  }
  const Eigen::Vector3d solution = a.colPivHouseholderQr().solve(b);
  cad::Circle3d circle;
  circle.centre_mm = mean + solution(0) * u + solution(1) * w;
  circle.normal = normal;
  circle.radius_mm = std::sqrt(solution(2) + solution(0) * solution(0) + solution(1) * solution(1));
  return circle;
}

// The line exact stereo reconstructs from the limbs of `cylinder` on side `side` seen from the
// camera centres `left` and `right` (part frame): the intersection of the two tangent planes.
// Nothing when a camera lies inside the cylinder's radius or the planes are parallel.
std::optional<std::array<Eigen::Vector3d, 2>> StereoLimb(const ModelCylinder& cylinder,
                                                         int side,
                                                         const Eigen::Vector3d& left,
                                                         const Eigen::Vector3d& right) {
  const auto left_lines = CylinderLimbs(cylinder, left);
  const auto right_lines = CylinderLimbs(cylinder, right);
  if (!left_lines || !right_lines) return std::nullopt;
  const Eigen::Vector3d& a = cylinder.axis;
  const Eigen::Vector3d on_left = (*left_lines)[side].start_mm;
  const Eigen::Vector3d on_right = (*right_lines)[side].start_mm;
  const Eigen::Vector3d left_normal = a.cross(on_left - left).normalized();
  const Eigen::Vector3d right_normal = a.cross(on_right - right).normalized();
  if (left_normal.cross(right_normal).norm() < 1e-9) return std::nullopt;
  Eigen::Matrix3d planes;
  planes.row(0) = left_normal.transpose();
  planes.row(1) = right_normal.transpose();
  planes.row(2) = a.transpose();
  const Eigen::Vector3d start = planes.colPivHouseholderQr().solve(
      Eigen::Vector3d(left_normal.dot(left), right_normal.dot(right), a.dot(cylinder.start_mm)));
  return std::array<Eigen::Vector3d, 2>{start, start + cylinder.length_mm * a};
}

// The limb truth of both views of the frame (left, right).
std::array<ViewLimbs, 2> FrameLimbs(const TruthSilhouettes& silhouettes,
                                    const scenes::FrameTruth& frame) {
  try {
    return {ComputeViewLimbs({}, silhouettes.models, silhouettes.rig.left, frame.left),
            ComputeViewLimbs({}, silhouettes.models, silhouettes.rig.right, frame.right)};
  } catch (const std::invalid_argument& error) {
    throw std::runtime_error("TruthObservation: frame " + std::to_string(frame.im_id) + ": " +
                             error.what());
  }
}

// The silhouette lines of instance `i` visible enough in both views (`limbs`: FrameLimbs),
// appended to `observed`.
void AddSilhouettes(const TruthObservationOptions& options,
                    const TruthSilhouettes& silhouettes,
                    const scenes::FrameTruth& frame,
                    const std::array<ViewLimbs, 2>& limbs,
                    size_t i,
                    const std::function<Eigen::Vector3d()>& noise,
                    ObservedWireframe& observed) {
  // FrameLimbs has refused a frame with an obj_id of no model.
  const int obj_id = frame.left.gt[i].obj_id;
  const auto model = std::find_if(silhouettes.models.begin(),
                                  silhouettes.models.end(),
                                  [&](const MatcherModel& m) { return m.obj_id == obj_id; });
  if (model == silhouettes.models.end() || model->cylinders.empty()) return;
  // Visible fraction of each (cylinder, side) limb, and the camera centres, in each view.
  std::array<std::map<std::pair<int, int>, double>, 2> fractions;
  std::array<Eigen::Vector3d, 2> centres_in_part;
  for (int v = 0; v < 2; ++v) {
    const scenes::ViewTruth& view = v == 0 ? frame.left : frame.right;
    for (const ProjectedLimb& limb : limbs[v].at(i)) {
      fractions[v][{limb.cylinder, limb.side}] = limb.VisibleFraction();
    }
    centres_in_part[v] = PoseOf(view.gt.at(i)).inverse().translation();
  }
  const Eigen::Isometry3d left_from_part = PoseOf(frame.left.gt[i]);
  for (const auto& [limb, left_fraction] : fractions[0]) {
    const auto right = fractions[1].find(limb);
    if (left_fraction < options.min_visible_fraction || right == fractions[1].end() ||
        right->second < options.min_visible_fraction) {
      continue;
    }
    const auto line = StereoLimb(
        model->cylinders[limb.first], limb.second, centres_in_part[0], centres_in_part[1]);
    if (!line) continue;
    ObservedEdge edge;
    edge.start = static_cast<int>(observed.vertices_mm.size());
    edge.end = edge.start + 1;
    for (const Eigen::Vector3d& end : *line)
      observed.vertices_mm.push_back(left_from_part * end + noise());
    observed.edges.push_back(edge);
  }
}

}  // namespace

void TruthObservationOptions::Check() const {
  if (!(min_visible_fraction >= 0.0 && min_visible_fraction <= 1.0)) {
    throw std::invalid_argument(
        "TruthObservationOptions.min_visible_fraction must be in [0, 1], got " +
        std::to_string(min_visible_fraction));
  }
  if (!(noise_mm >= 0.0)) {
    throw std::invalid_argument("TruthObservationOptions.noise_mm must be >= 0, got " +
                                std::to_string(noise_mm));
  }
}

double VisibleEdgeFraction(const scenes::InstanceFeatures& features,
                           int model_edge,
                           const cad::WireframeModel& model,
                           const Eigen::Isometry3d& cam_from_part,
                           const Eigen::Matrix3d& cam_K) {
  const cad::WireframeEdge& edge = model.edges.at(model_edge);
  const auto project = [&](const Eigen::Vector3d& point_in_part) -> Eigen::Vector2d {
    return (cam_K * (cam_from_part * point_in_part)).hnormalized();
  };
  const double full_px =
      (project(model.vertices_mm.at(edge.end)) - project(model.vertices_mm.at(edge.start))).norm();
  if (!(full_px > 0.0)) return 0.0;
  for (const scenes::ProjectedEdge& projected : features.lines) {
    if (projected.model_edge != model_edge) continue;
    double visible_px = 0.0;
    for (const Eigen::Vector4d& s : projected.segments_px) {
      visible_px += (s.tail<2>() - s.head<2>()).norm();
    }
    return std::min(1.0, visible_px / full_px);
  }
  return 0.0;
}

double VisibleCircleFraction(const scenes::InstanceFeatures& features, int model_circle) {
  for (const scenes::ProjectedCircle& projected : features.circles) {
    if (projected.model_circle != model_circle) continue;
    double visible_rad = 0.0;
    for (const Eigen::Vector2d& arc : projected.visible_arcs_rad) visible_rad += arc(1) - arc(0);
    return std::min(1.0, visible_rad / (2.0 * std::numbers::pi));
  }
  return 0.0;
}

ObservedWireframe TruthObservation(const TruthObservationOptions& options,
                                   const scenes::FrameTruth& frame,
                                   const std::map<int, const cad::Part*>& part_by_obj_id,
                                   const TruthSilhouettes* silhouettes) {
  options.Check();
  std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ULL +
                      static_cast<std::uint64_t>(frame.im_id));
  std::normal_distribution<double> normal(0.0, 1.0);
  // Drawn one coordinate at a time: the order of evaluation of constructor arguments is
  // unspecified, and the noise must not depend on the compiler.
  const std::function<Eigen::Vector3d()> noise = [&] {
    Eigen::Vector3d offset;
    for (int k = 0; k < 3; ++k) offset(k) = options.noise_mm * normal(rng);
    return offset;
  };
  ObservedWireframe observed;
  const std::array<ViewLimbs, 2> limbs =
      silhouettes ? FrameLimbs(*silhouettes, frame) : std::array<ViewLimbs, 2>{};
  for (size_t i = 0; i < frame.left.gt.size(); ++i) {
    const int obj_id = frame.left.gt[i].obj_id;
    const auto found = part_by_obj_id.find(obj_id);
    if (found == part_by_obj_id.end()) {
      throw std::runtime_error("TruthObservation: frame " + std::to_string(frame.im_id) +
                               " has obj_id " + std::to_string(obj_id) + " without a model");
    }
    const cad::WireframeModel& model = found->second->wireframe;
    const Eigen::Isometry3d left_from_part = PoseOf(frame.left.gt[i]);
    const Eigen::Isometry3d right_from_part = PoseOf(frame.right.gt.at(i));
    const scenes::InstanceFeatures& left = frame.left.features.at(i);
    const scenes::InstanceFeatures& right = frame.right.features.at(i);
    // Vertices once per instance, so kept edges stay connected as in the model.
    const int first_vertex = static_cast<int>(observed.vertices_mm.size());
    for (const Eigen::Vector3d& v : model.vertices_mm) {
      observed.vertices_mm.push_back(left_from_part * v + noise());
    }
    for (size_t e = 0; e < model.edges.size(); ++e) {
      // Seams are no creases: stereo never sees them (thesis Fig. 5-10).
      if (model.edges[e].seam) continue;
      const int index = static_cast<int>(e);
      if (VisibleEdgeFraction(left, index, model, left_from_part, frame.left.camera.cam_K) <
              options.min_visible_fraction ||
          VisibleEdgeFraction(right, index, model, right_from_part, frame.right.camera.cam_K) <
              options.min_visible_fraction) {
        continue;
      }
      ObservedEdge edge;
      edge.start = first_vertex + model.edges[e].start;
      edge.end = first_vertex + model.edges[e].end;
      observed.edges.push_back(edge);
    }
    for (size_t c = 0; c < model.circles.size(); ++c) {
      const int index = static_cast<int>(c);
      if (VisibleCircleFraction(left, index) < options.min_visible_fraction ||
          VisibleCircleFraction(right, index) < options.min_visible_fraction) {
        continue;
      }
      const cad::Circle3d& circle = model.circles[c];
      ObservedCircle observed_circle;
      observed_circle.circle.centre_mm = left_from_part * circle.centre_mm;
      observed_circle.circle.normal = (left_from_part.linear() * circle.normal).normalized();
      observed_circle.circle.radius_mm = circle.radius_mm;
      if (options.noise_mm > 0.0) {
        const Eigen::Vector3d n = observed_circle.circle.normal;
        const Eigen::Vector3d u = n.unitOrthogonal();
        const Eigen::Vector3d w = n.cross(u);
        std::vector<Eigen::Vector3d> points;
        for (int k = 0; k < kCirclePoints; ++k) {
          const double angle = 2.0 * std::numbers::pi * k / kCirclePoints;
          points.push_back(observed_circle.circle.centre_mm +
                           circle.radius_mm * (std::cos(angle) * u + std::sin(angle) * w) +
                           noise());
        }
        observed_circle.circle = FitCircle(points);
      }
      observed.circles.push_back(observed_circle);
    }
    if (silhouettes) AddSilhouettes(options, *silhouettes, frame, limbs, i, noise, observed);
  }
  return observed;
}

std::ostream& operator<<(std::ostream& os, const TruthObservationOptions& options) {
  return os << "TruthObservationOptions{min_visible_fraction=" << options.min_visible_fraction
            << ", noise_mm=" << options.noise_mm << ", seed=" << options.seed << "}";
}

}  // namespace palletlab::recog
