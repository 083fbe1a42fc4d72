// Exact-predicate-free triangle–triangle intersection with a distance tolerance, after Möller
// ("A fast triangle-triangle intersection test", 1997): signed distances of each triangle's
// corners to the other's plane, the two intervals on the planes' common line, and a 2-D overlap
// test for coplanar pairs. Used by scenes/scene_validation.h to find parts that intersect.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <ostream>

namespace palletlab::cad {

// Three corners, any frame, mm.
using Triangle3d = std::array<Eigen::Vector3d, 3>;

struct TriangleIntersection {
  // Both triangles lie in one plane (every corner of each within the tolerance of the other's
  // plane); `segment_*` are then unset (zero) and the triangles overlap in that plane.
  bool coplanar = false;
  // Non-coplanar: the common part of the two triangles, a segment on the line where their planes
  // meet (a point when they touch at a corner or an edge crosses a corner), mm.
  Eigen::Vector3d segment_start_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d segment_end_mm = Eigen::Vector3d::Zero();
  // Non-coplanar: the farthest corner of `a` on either side of b's plane (signed distances along
  // b's normal, min ≤ 0 ≤ max after snapping corners within the tolerance to 0), and likewise of
  // `b` relative to a's plane, mm. Both straddle the other's plane when min < 0 < max.
  double a_min_distance_mm = 0.0;
  double a_max_distance_mm = 0.0;
  double b_min_distance_mm = 0.0;
  double b_max_distance_mm = 0.0;

  double SegmentLengthMm() const { return (segment_end_mm - segment_start_mm).norm(); }
};

// Where triangles `a` and `b` meet, including touching (a shared point, an edge on the other's
// face, overlapping coplanar faces); nothing when they are apart. Corners within `tolerance_mm` of
// the other triangle's plane count as on it, so triangles closer than about that touch. A
// degenerate triangle (area below 1e-12 mm² relative to its size) meets nothing. Throws
// std::invalid_argument for a negative tolerance.
std::optional<TriangleIntersection> IntersectTriangles(const Triangle3d& a,
                                                       const Triangle3d& b,
                                                       double tolerance_mm = 0.0);

// True when the closed 2-D triangles share a point (edges touching included), mm.
bool TrianglesOverlap2d(const std::array<Eigen::Vector2d, 3>& a,
                        const std::array<Eigen::Vector2d, 3>& b,
                        double tolerance_mm = 0.0);

// Distance from `point` to the closed triangle `triangle`, mm (Ericson's closest-point regions).
double PointTriangleDistance(const Eigen::Vector3d& point, const Triangle3d& triangle);

// The ray origin + s·direction (s > 0) crosses the triangle's interior: the distance s of the hit,
// or nothing (Möller–Trumbore; hits within 1e-12 of an edge in barycentric terms are kept).
std::optional<double> RayTriangleHit(const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction,
                                     const Triangle3d& triangle);

std::ostream& operator<<(std::ostream& os, const TriangleIntersection& intersection);

}  // namespace palletlab::cad
