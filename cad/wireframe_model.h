// The recognition model of a part (thesis §5.2, §7.2.2): straight edges as a graph of 3-D
// vertices and edges, circles as (centre, normal × radius), and the part's symmetry group.
// Everything is in the part frame, in millimetres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ostream>
#include <vector>

namespace palletlab::cad {

// A straight model edge between two vertices of the wireframe graph.
struct WireframeEdge {
  int start = 0;  // index into WireframeModel::vertices_mm
  int end = 0;    // index into WireframeModel::vertices_mm
  // A seam a CAD system inserts on a curved surface (thesis Fig. 5-10): no crease is there, so it
  // is invisible in images, but it fixes the rotation of a solid of revolution.
  bool seam = false;
};

struct Circle3d {
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit; the sign carries no meaning
  double radius_mm = 0.0;
};

// A continuous rotational symmetry (solid of revolution), as BOP's `symmetries_continuous`:
// rotation by any angle about `axis` through `offset_mm`.
struct ContinuousSymmetry {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();
};

// The rotations that map the part onto itself. `discrete` always holds the identity first; for a
// part with continuous symmetries it holds the discrete symmetries that remain once the
// continuous ones are factored out (e.g. the flip of a cylinder end for end), as BOP does.
struct SymmetryGroup {
  std::vector<Eigen::Isometry3d> discrete{Eigen::Isometry3d::Identity()};  // part_from_part
  std::vector<ContinuousSymmetry> continuous;
};

struct WireframeModel {
  std::vector<Eigen::Vector3d> vertices_mm;
  std::vector<WireframeEdge> edges;
  std::vector<Circle3d> circles;
  SymmetryGroup symmetries;
};

// Total length of the non-seam straight edges plus the circumferences of the circles, mm: the
// "model length" the matcher's reject threshold δ1 is relative to (thesis §5.5.4).
double VisibleFeatureLength(const WireframeModel& model);

// The model with every vertex, circle and symmetry mapped by `target_from_part`.
WireframeModel Transformed(const WireframeModel& model, const Eigen::Isometry3d& target_from_part);

std::ostream& operator<<(std::ostream& os, const WireframeEdge& edge);
std::ostream& operator<<(std::ostream& os, const Circle3d& circle);
std::ostream& operator<<(std::ostream& os, const ContinuousSymmetry& symmetry);
std::ostream& operator<<(std::ostream& os, const WireframeModel& model);

}  // namespace palletlab::cad
