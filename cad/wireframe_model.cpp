#include "cad/wireframe_model.h"

#include <numbers>

namespace palletlab::cad {

double VisibleFeatureLength(const WireframeModel& model) {
  double length = 0.0;
  for (const WireframeEdge& e : model.edges) {
    if (!e.seam) length += (model.vertices_mm[e.end] - model.vertices_mm[e.start]).norm();
  }
  for (const Circle3d& c : model.circles) length += 2.0 * std::numbers::pi * c.radius_mm;
  return length;
}

WireframeModel Transformed(const WireframeModel& model, const Eigen::Isometry3d& target_from_part) {
  WireframeModel out = model;
  for (Eigen::Vector3d& v : out.vertices_mm) v = target_from_part * v;
  for (Circle3d& c : out.circles) {
    c.centre_mm = target_from_part * c.centre_mm;
    c.normal = target_from_part.linear() * c.normal;
  }
  // A symmetry S of the part becomes T S T⁻¹ in the target frame.
  const Eigen::Isometry3d part_from_target = target_from_part.inverse();
  for (Eigen::Isometry3d& s : out.symmetries.discrete) {
    s = target_from_part * s * part_from_target;
  }
  for (ContinuousSymmetry& s : out.symmetries.continuous) {
    s.axis = target_from_part.linear() * s.axis;
    s.offset_mm = target_from_part * s.offset_mm;
  }
  return out;
}

std::ostream& operator<<(std::ostream& os, const WireframeEdge& edge) {
  return os << "WireframeEdge{" << edge.start << "->" << edge.end << (edge.seam ? ", seam" : "")
            << "}";
}

std::ostream& operator<<(std::ostream& os, const Circle3d& circle) {
  return os << "Circle3d{centre_mm=(" << circle.centre_mm.transpose() << "), normal=("
            << circle.normal.transpose() << "), radius_mm=" << circle.radius_mm << "}";
}

std::ostream& operator<<(std::ostream& os, const ContinuousSymmetry& symmetry) {
  return os << "ContinuousSymmetry{axis=(" << symmetry.axis.transpose() << "), offset_mm=("
            << symmetry.offset_mm.transpose() << ")}";
}

std::ostream& operator<<(std::ostream& os, const WireframeModel& model) {
  return os << "WireframeModel{" << model.vertices_mm.size() << " vertices, " << model.edges.size()
            << " edges, " << model.circles.size() << " circles, "
            << model.symmetries.discrete.size() << " discrete and "
            << model.symmetries.continuous.size() << " continuous symmetries}";
}

}  // namespace palletlab::cad
