#include "recog/matcher_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace palletlab::recog {

MatcherModel PrepareModel(const std::string& name,
                          int obj_id,
                          const cad::WireframeModel& wireframe,
                          const cad::TriangleMesh& mesh) {
  MatcherModel model;
  model.mesh = mesh;
  model.name = name;
  model.obj_id = obj_id;
  model.wireframe = wireframe;
  const int vertex_count = static_cast<int>(wireframe.vertices_mm.size());
  model.vertex_degree.assign(wireframe.vertices_mm.size(), 0);
  for (size_t e = 0; e < wireframe.edges.size(); ++e) {
    const cad::WireframeEdge& edge = wireframe.edges[e];
    if (edge.start < 0 || edge.start >= vertex_count || edge.end < 0 || edge.end >= vertex_count) {
      throw std::invalid_argument("PrepareModel: model '" + name + "' edge " + std::to_string(e) +
                                  " refers to a missing vertex");
    }
    if (edge.seam) continue;
    ModelLine line;
    line.edge = static_cast<int>(e);
    line.start_vertex = edge.start;
    line.end_vertex = edge.end;
    line.start_mm = wireframe.vertices_mm[edge.start];
    line.end_mm = wireframe.vertices_mm[edge.end];
    line.length_mm = (line.end_mm - line.start_mm).norm();
    if (line.length_mm <= 0.0) continue;
    model.lines.push_back(line);
    ++model.vertex_degree[edge.start];
    ++model.vertex_degree[edge.end];
  }
  for (const cad::Circle3d& circle : wireframe.circles) {
    if (!(circle.radius_mm > 0.0)) {
      throw std::invalid_argument("PrepareModel: model '" + name + "' has a circle of radius <= 0");
    }
  }
  // Corners: every ordered pair of visible edges at a common vertex.
  for (size_t i = 0; i < model.lines.size(); ++i) {
    for (size_t j = 0; j < model.lines.size(); ++j) {
      if (i == j) continue;
      const ModelLine& a = model.lines[i];
      const ModelLine& b = model.lines[j];
      int vertex = -1;
      if (a.start_vertex == b.start_vertex || a.start_vertex == b.end_vertex)
        vertex = a.start_vertex;
      if (a.end_vertex == b.start_vertex || a.end_vertex == b.end_vertex) vertex = a.end_vertex;
      if (vertex < 0) continue;
      const Eigen::Vector3d& corner = wireframe.vertices_mm[vertex];
      const Eigen::Vector3d da =
          ((a.start_vertex == vertex ? a.end_mm : a.start_mm) - corner).normalized();
      const Eigen::Vector3d db =
          ((b.start_vertex == vertex ? b.end_mm : b.start_mm) - corner).normalized();
      model.corners.push_back({vertex, static_cast<int>(i), static_cast<int>(j), da.dot(db)});
    }
  }
  model.length_mm = cad::VisibleFeatureLength(wireframe);
  if (!(model.length_mm > 0.0)) {
    throw std::invalid_argument("PrepareModel: model '" + name + "' has no visible feature");
  }
  model.box_min_mm = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  model.box_max_mm = -model.box_min_mm;
  for (const ModelLine& line : model.lines) {
    for (const Eigen::Vector3d& p : {line.start_mm, line.end_mm}) {
      model.box_min_mm = model.box_min_mm.cwiseMin(p);
      model.box_max_mm = model.box_max_mm.cwiseMax(p);
    }
  }
  for (const cad::Circle3d& circle : wireframe.circles) {
    // Extent of a circle along axis i: radius · sqrt(1 − n_i²).
    const Eigen::Vector3d n = circle.normal.normalized();
    const Eigen::Vector3d extent =
        circle.radius_mm * (Eigen::Vector3d::Ones() - n.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
    model.box_min_mm = model.box_min_mm.cwiseMin(circle.centre_mm - extent);
    model.box_max_mm = model.box_max_mm.cwiseMax(circle.centre_mm + extent);
  }
  for (const ModelLine& line : model.lines) {
    const int count =
        std::max(1, static_cast<int>(std::ceil(line.length_mm / kFeatureSampleSpacingMm)));
    for (int k = 0; k < count; ++k) {
      const double t = (k + 0.5) / count;
      model.samples.push_back(
          {line.start_mm + t * (line.end_mm - line.start_mm), line.length_mm / count});
    }
  }
  for (const cad::Circle3d& circle : wireframe.circles) {
    const double circumference = 2.0 * std::numbers::pi * circle.radius_mm;
    const int count =
        std::max(8, static_cast<int>(std::ceil(circumference / kFeatureSampleSpacingMm)));
    const Eigen::Vector3d n = circle.normal.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d w = n.cross(u);
    for (int k = 0; k < count; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / count;
      model.samples.push_back(
          {circle.centre_mm + circle.radius_mm * (std::cos(angle) * u + std::sin(angle) * w),
           circumference / count});
    }
  }
  return model;
}

double LowestHeight(const MatcherModel& model,
                    const Eigen::Vector3d& up_in_part,
                    const Eigen::Vector3d& point_in_part) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const ModelLine& line : model.lines) {
    lowest = std::min(lowest, up_in_part.dot(line.start_mm - point_in_part));
    lowest = std::min(lowest, up_in_part.dot(line.end_mm - point_in_part));
  }
  for (const cad::Circle3d& circle : model.wireframe.circles) {
    // The lowest point of a circle lies radius · sin(angle between normal and up) below its centre.
    const double cosine = std::abs(circle.normal.normalized().dot(up_in_part));
    const double sine = std::sqrt(std::max(0.0, 1.0 - cosine * cosine));
    lowest = std::min(lowest,
                      up_in_part.dot(circle.centre_mm - point_in_part) - circle.radius_mm * sine);
  }
  return lowest;
}

std::ostream& operator<<(std::ostream& os, const MatcherModel& model) {
  return os << "MatcherModel{'" << model.name << "' obj " << model.obj_id << ", "
            << model.lines.size() << " lines, " << model.wireframe.circles.size() << " circles, "
            << model.corners.size() << " corners, length " << model.length_mm << " mm}";
}

}  // namespace palletlab::recog
