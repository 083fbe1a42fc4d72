// 3-D convex hull of a point set with coplanar triangles merged into polygonal faces. The
// stable-pose solver (stable_poses.h) rests parts on the faces of this hull: a part lies on the
// pallet on its convex hull (thesis §5.7.2, the supporting surface; §6.2, stable positions).
// Hand-written quickhull because none of our dependencies has one: Eigen has no hull at all and
// OpenCV's cv::convexHull is 2-D only.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ostream>
#include <vector>

namespace palletlab::cad {

struct ConvexHullOptions {
  // Points closer than this to a face plane count as on it: they neither grow the hull nor
  // split a face. Neighbouring triangles whose vertices all lie within it of a common plane are
  // merged into one polygonal face, mm. Raised internally to a few ulps of the coordinates.
  double coplanar_tolerance_mm = 1e-6;

  // Throws std::invalid_argument naming the field when a value is out of range.
  void Check() const;
};

struct ConvexHullFace {
  // Corners of the face, indices into ConvexHull::vertices_mm, counter-clockwise seen from
  // outside. Corners on a straight edge are removed, so consecutive edges are never collinear.
  std::vector<int> vertex_indices;
  // neighbour_faces[k] is the face across the edge (vertex_indices[k], vertex_indices[k+1]).
  std::vector<int> neighbour_faces;
  // Unit outward normal (Newell's area-weighted normal of the polygon), part frame.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  // Plane offset: normal · x = offset_mm on the face (the largest value over its corners), mm.
  double offset_mm = 0.0;
};

struct ConvexHull {
  // Hull corners in the frame of the input points, mm.
  std::vector<Eigen::Vector3d> vertices_mm;
  // source_indices[i] is the index in the input of vertices_mm[i].
  std::vector<int> source_indices;
  std::vector<ConvexHullFace> faces;
};

// Convex hull of `points_mm` (any frame, mm). Duplicate, coplanar and collinear points are
// allowed. Throws std::invalid_argument when the points span no volume (fewer than four points,
// or all within the tolerance of a plane), std::runtime_error if the merged faces do not form a
// closed polyhedron (a numerical failure).
ConvexHull ComputeConvexHull(const ConvexHullOptions& options,
                             const std::vector<Eigen::Vector3d>& points_mm);

// Area of a face, mm².
double FaceArea(const ConvexHull& hull, int face_index);

std::ostream& operator<<(std::ostream& os, const ConvexHullFace& face);
std::ostream& operator<<(std::ostream& os, const ConvexHull& hull);

}  // namespace palletlab::cad
