// Ground truth of the image features of one view (DESIGN §3.2 features_left.json /
// features_right.json): for every ground-truth instance, the projections of its model's straight
// edges (the visible pieces as pixel segments) and circles (the image ellipse as a conic, and the
// visible arcs). These are what the recogniser's 2-D stages are scored against (thesis §4.2-§4.3).
// Only the container: the renderer (sim/) fills it; scenes/bop_json.h reads and writes it.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <vector>

namespace palletlab::scenes {

// The visible image of one straight model edge.
struct ProjectedEdge {
  int model_edge = 0;  // index into the instance's WireframeModel::edges
  // Visible pieces, each (x0, y0, x1, y1) in distorted pixels (DESIGN §2 pixel convention).
  std::vector<Eigen::Vector4d> segments_px;

  bool operator==(const ProjectedEdge&) const = default;
};

// The image of one model circle: an ellipse a x² + b x y + c y² + d x + e y + f = 0 in
// undistorted pixel coordinates, and the parameter intervals [t0, t1] (radians, t0 < t1, along the
// circle in the sense given by its normal; the zero direction is the filler's, documented in sim/)
// of the arcs that are visible.
struct ProjectedCircle {
  int model_circle = 0;  // index into the instance's WireframeModel::circles
  Eigen::Matrix<double, 6, 1> conic = Eigen::Matrix<double, 6, 1>::Zero();  // (a, b, c, d, e, f)
  std::vector<Eigen::Vector2d> visible_arcs_rad;

  bool operator==(const ProjectedCircle&) const = default;
};

// The features of one ground-truth instance in one view.
struct InstanceFeatures {
  std::vector<ProjectedEdge> lines;
  std::vector<ProjectedCircle> circles;

  bool operator==(const InstanceFeatures&) const = default;
};

// The features of one view of a frame, indexed like scene_gt (gt index).
using ViewFeatures = std::vector<InstanceFeatures>;

std::ostream& operator<<(std::ostream& os, const ProjectedEdge& edge);
std::ostream& operator<<(std::ostream& os, const ProjectedCircle& circle);
std::ostream& operator<<(std::ostream& os, const InstanceFeatures& features);

}  // namespace palletlab::scenes
