// A model as the wireframe matcher uses it (thesis §5.2, eq. 38: M = (G_m, C_m, S_m)): the
// part's wireframe with what hypothesis generation and testing derive from it once — the visible
// straight edges (seams removed, Fig. 5-10), the corners for preference function s1, the vertex
// degrees for s2, the model length for δ1 and the part-frame bounding box for the rigidity check.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"

namespace palletlab::recog {

// A visible straight model edge, part frame, mm.
struct ModelLine {
  int edge = 0;  // index into WireframeModel::edges; −1 for a silhouette line (LimbLines)
  int start_vertex = 0;
  int end_vertex = 0;
  Eigen::Vector3d start_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_mm = Eigen::Vector3d::Zero();
  double length_mm = 0.0;
};

// Two visible model edges sharing the vertex `vertex` (the model side of s1), ordered: (first,
// second) and (second, first) are both listed.
struct ModelCorner {
  int vertex = 0;
  int first = 0;        // index into MatcherModel::lines
  int second = 0;       // index into MatcherModel::lines
  double cosine = 0.0;  // of the angle between the edges, both directed away from the vertex
};

// A point on a visible model feature (straight edge or circle), part frame, standing for
// `length_mm` of it: the features the verification of recog/visible_coverage.h predicts.
struct FeatureSample {
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
  double length_mm = 0.0;
};

// An outer cylindrical surface of a solid of revolution between two coaxial model circles of one
// radius (verified on the mesh, outward normals pointing away from the axis; a bore has no
// silhouette), part frame, mm. Its silhouette (limb) lines seen from a camera are observable
// straight edges that no wireframe edge stands for.
struct ModelCylinder {
  Eigen::Vector3d start_mm = Eigen::Vector3d::Zero();  // centre of the first circle
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();     // unit, towards the second circle
  double length_mm = 0.0;
  double radius_mm = 0.0;
};

struct MatcherModel {
  std::string name;
  int obj_id = 0;
  cad::WireframeModel wireframe;  // part frame, mm
  std::vector<ModelLine> lines;
  std::vector<ModelCorner> corners;
  std::vector<int> vertex_degree;                        // visible edges at each vertex
  double length_mm = 0.0;                                // cad::VisibleFeatureLength
  Eigen::Vector3d box_min_mm = Eigen::Vector3d::Zero();  // of vertices and circles, part frame
  Eigen::Vector3d box_max_mm = Eigen::Vector3d::Zero();
  // The part's surface (part frame, mm), for predicting which features a pose shows; empty when
  // the model was prepared from a wireframe alone (no visibility prediction then).
  cad::TriangleMesh mesh;
  // Whether `mesh` is closed and every shell of it wound outwards (cad::IsClosedManifold, a
  // positive signed volume per connected shell): a ray from outside then enters it through a
  // face turned towards the ray's origin first, so visibility tests may skip the faces turned
  // away (recog/visible_coverage.cpp).
  bool mesh_closed_outward = false;
  // Samples of the visible straight edges and circles, at most kFeatureSampleSpacingMm apart.
  std::vector<FeatureSample> samples;
  // Cylindrical surfaces (only for a model with a continuous symmetry and a mesh).
  std::vector<ModelCylinder> cylinders;
};

// Largest distance of neighbouring feature samples, mm.
inline constexpr double kFeatureSampleSpacingMm = 2.0;

// Throws std::invalid_argument when an edge refers to a missing vertex, a circle has a
// non-positive radius or the model has no visible feature.
// `mesh` (part frame, mm) may be empty.
MatcherModel PrepareModel(const std::string& name,
                          int obj_id,
                          const cad::WireframeModel& wireframe,
                          const cad::TriangleMesh& mesh = {});

// The two silhouette lines of one cylinder seen from `camera_in_part` (the generators where the
// viewing rays touch the surface), part frame; nothing for a camera inside its radius.
std::optional<std::array<ModelLine, 2>> CylinderLimbs(const ModelCylinder& cylinder,
                                                      const Eigen::Vector3d& camera_in_part);

// The two silhouette lines of every cylinder of the model seen from `camera_in_part` (the
// generators where the viewing rays touch the surface), part frame; none for a camera inside a
// cylinder's radius.
std::vector<ModelLine> LimbLines(const MatcherModel& model, const Eigen::Vector3d& camera_in_part);

// The lowest point of the model's vertices and circles above the plane with unit normal
// `up_in_part` through `point_in_part`, mm (negative below).
double LowestHeight(const MatcherModel& model,
                    const Eigen::Vector3d& up_in_part,
                    const Eigen::Vector3d& point_in_part);

std::ostream& operator<<(std::ostream& os, const MatcherModel& model);

}  // namespace palletlab::recog
