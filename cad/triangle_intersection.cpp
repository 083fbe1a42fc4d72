#include "cad/triangle_intersection.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace palletlab::cad {
namespace {

// Unit normal of a triangle, or nothing when its area is negligible next to its size.
std::optional<Eigen::Vector3d> UnitNormal(const Triangle3d& t) {
  const Eigen::Vector3d cross = (t[1] - t[0]).cross(t[2] - t[0]);
  const double size_sq = std::max(
      {(t[1] - t[0]).squaredNorm(), (t[2] - t[1]).squaredNorm(), (t[0] - t[2]).squaredNorm()});
  if (!(cross.norm() > 1e-12 * size_sq)) return std::nullopt;
  return cross.normalized();
}

// Signed distances of the corners of `t` to the plane (normal, point), snapped to 0 within tol.
Eigen::Vector3d SnappedDistances(const Triangle3d& t,
                                 const Eigen::Vector3d& normal,
                                 const Eigen::Vector3d& point,
                                 double tolerance_mm) {
  Eigen::Vector3d d;
  for (int i = 0; i < 3; ++i) {
    d[i] = normal.dot(t[i] - point);
    if (std::abs(d[i]) <= tolerance_mm) d[i] = 0.0;
  }
  return d;
}

bool AllOneSide(const Eigen::Vector3d& d) {
  return (d.array() > 0.0).all() || (d.array() < 0.0).all();
}

// The part of triangle `t` on the plane its snapped distances `d` refer to: corners on the plane
// and edge crossings, as positions along `direction` (a unit vector in that plane), with the
// extreme points.
struct LineInterval {
  double min_t = 0.0;
  double max_t = 0.0;
  Eigen::Vector3d min_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_point = Eigen::Vector3d::Zero();
};

LineInterval IntervalOnPlane(const Triangle3d& t,
                             const Eigen::Vector3d& d,
                             const Eigen::Vector3d& direction) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (d[i] == 0.0) points.push_back(t[i]);
    if (d[i] * d[j] < 0.0) points.push_back(t[i] + (t[j] - t[i]) * (d[i] / (d[i] - d[j])));
  }
  LineInterval interval;
  interval.min_t = interval.max_t = direction.dot(points.front());
  interval.min_point = interval.max_point = points.front();
  for (const Eigen::Vector3d& p : points) {
    const double s = direction.dot(p);
    if (s < interval.min_t) {
      interval.min_t = s;
      interval.min_point = p;
    }
    if (s > interval.max_t) {
      interval.max_t = s;
      interval.max_point = p;
    }
  }
  return interval;
}

double Cross2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double PointSegmentDistance2d(const Eigen::Vector2d& p,
                              const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length_sq = ab.squaredNorm();
  const double s = length_sq > 0.0 ? std::clamp((p - a).dot(ab) / length_sq, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

bool SegmentsMeet2d(const Eigen::Vector2d& p0,
                    const Eigen::Vector2d& p1,
                    const Eigen::Vector2d& q0,
                    const Eigen::Vector2d& q1,
                    double tolerance_mm) {
  const double o1 = Cross2d(p1 - p0, q0 - p0);
  const double o2 = Cross2d(p1 - p0, q1 - p0);
  const double o3 = Cross2d(q1 - q0, p0 - q0);
  const double o4 = Cross2d(q1 - q0, p1 - q0);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) {
    return true;  // proper crossing
  }
  return std::min({PointSegmentDistance2d(q0, p0, p1),
                   PointSegmentDistance2d(q1, p0, p1),
                   PointSegmentDistance2d(p0, q0, q1),
                   PointSegmentDistance2d(p1, q0, q1)}) <= tolerance_mm;
}

// Point inside (or within tolerance of) a 2-D triangle of either orientation.
bool InsideTriangle2d(const Eigen::Vector2d& p,
                      const std::array<Eigen::Vector2d, 3>& t,
                      double tolerance_mm) {
  const double orientation = Cross2d(t[1] - t[0], t[2] - t[0]) >= 0.0 ? 1.0 : -1.0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d edge = t[(i + 1) % 3] - t[i];
    const double length = edge.norm();
    if (length == 0.0) return false;
    if (orientation * Cross2d(edge, p - t[i]) / length < -tolerance_mm) return false;
  }
  return true;
}

}  // namespace

bool TrianglesOverlap2d(const std::array<Eigen::Vector2d, 3>& a,
                        const std::array<Eigen::Vector2d, 3>& b,
                        double tolerance_mm) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (SegmentsMeet2d(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3], tolerance_mm)) return true;
    }
  }
  // No edges meet: either one triangle lies inside the other or they are apart.
  return InsideTriangle2d(a[0], b, tolerance_mm) || InsideTriangle2d(b[0], a, tolerance_mm);
}

std::optional<TriangleIntersection> IntersectTriangles(const Triangle3d& a,
                                                       const Triangle3d& b,
                                                       double tolerance_mm) {
  if (!(tolerance_mm >= 0.0)) {
    throw std::invalid_argument("IntersectTriangles: tolerance_mm must be >= 0");
  }
  const std::optional<Eigen::Vector3d> normal_a = UnitNormal(a);
  const std::optional<Eigen::Vector3d> normal_b = UnitNormal(b);
  if (!normal_a || !normal_b) return std::nullopt;

  // Step 1: each triangle must touch the other's plane.
  const Eigen::Vector3d da = SnappedDistances(a, *normal_b, b[0], tolerance_mm);
  if (AllOneSide(da)) return std::nullopt;
  const Eigen::Vector3d db = SnappedDistances(b, *normal_a, a[0], tolerance_mm);
  if (AllOneSide(db)) return std::nullopt;

  // Step 2: coplanar pairs (one lies in the other's plane) overlap in 2-D, projected along the
  // dominant axis of the plane's normal.
  const Eigen::Vector3d line = normal_a->cross(*normal_b);
  const bool a_in_b = (da.array() == 0.0).all();
  const bool b_in_a = (db.array() == 0.0).all();
  if (a_in_b || b_in_a || line.norm() < 1e-12) {
    const Eigen::Vector3d& n = a_in_b ? *normal_b : *normal_a;
    int drop = 0;
    n.cwiseAbs().maxCoeff(&drop);
    const int u = (drop + 1) % 3;
    const int v = (drop + 2) % 3;
    std::array<Eigen::Vector2d, 3> a2;
    std::array<Eigen::Vector2d, 3> b2;
    for (int i = 0; i < 3; ++i) {
      a2[i] = Eigen::Vector2d(a[i][u], a[i][v]);
      b2[i] = Eigen::Vector2d(b[i][u], b[i][v]);
    }
    if (!TrianglesOverlap2d(a2, b2, tolerance_mm)) return std::nullopt;
    TriangleIntersection result;
    result.coplanar = true;
    return result;
  }

  // Step 3: the two intervals where the triangles cross the common line must overlap.
  const Eigen::Vector3d direction = line.normalized();
  const LineInterval ia = IntervalOnPlane(a, da, direction);
  const LineInterval ib = IntervalOnPlane(b, db, direction);
  const double lo = std::max(ia.min_t, ib.min_t);
  const double hi = std::min(ia.max_t, ib.max_t);
  if (lo > hi + tolerance_mm) return std::nullopt;

  TriangleIntersection result;
  result.segment_start_mm = ia.min_t >= ib.min_t ? ia.min_point : ib.min_point;
  result.segment_end_mm = ia.max_t <= ib.max_t ? ia.max_point : ib.max_point;
  if (lo > hi) result.segment_end_mm = result.segment_start_mm;  // touching within tolerance
  result.a_min_distance_mm = da.minCoeff();
  result.a_max_distance_mm = da.maxCoeff();
  result.b_min_distance_mm = db.minCoeff();
  result.b_max_distance_mm = db.maxCoeff();
  return result;
}

double PointTriangleDistance(const Eigen::Vector3d& point, const Triangle3d& triangle) {
  // Closest point by Voronoi regions of the corners and edges (Ericson, Real-Time Collision
  // Detection §5.1.5); hand-written as Eigen has no such query.
  const Eigen::Vector3d& a = triangle[0];
  const Eigen::Vector3d& b = triangle[1];
  const Eigen::Vector3d& c = triangle[2];
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = point - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return (point - a).norm();
  const Eigen::Vector3d bp = point - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return (point - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    return (point - (a + ab * (d1 / (d1 - d3)))).norm();
  }
  const Eigen::Vector3d cp = point - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return (point - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    return (point - (a + ac * (d2 / (d2 - d6)))).norm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return (point - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denominator = va + vb + vc;
  if (!(std::abs(denominator) > 0.0)) {
    return std::min({(point - a).norm(), (point - b).norm(), (point - c).norm()});
  }
  const double v = vb / denominator;
  const double w = vc / denominator;
  return (point - (a + ab * v + ac * w)).norm();
}

std::optional<double> RayTriangleHit(const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction,
                                     const Triangle3d& triangle) {
  const Eigen::Vector3d e1 = triangle[1] - triangle[0];
  const Eigen::Vector3d e2 = triangle[2] - triangle[0];
  const Eigen::Vector3d p = direction.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return std::nullopt;
  const double inv_det = 1.0 / det;
  const Eigen::Vector3d s = origin - triangle[0];
  const double u = s.dot(p) * inv_det;
  if (u < -1e-12 || u > 1.0 + 1e-12) return std::nullopt;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = direction.dot(q) * inv_det;
  if (v < -1e-12 || u + v > 1.0 + 1e-12) return std::nullopt;
  const double distance = e2.dot(q) * inv_det;
  if (!(distance > 0.0)) return std::nullopt;
  return distance;
}

std::ostream& operator<<(std::ostream& os, const TriangleIntersection& intersection) {
  if (intersection.coplanar) return os << "TriangleIntersection{coplanar}";
  return os << "TriangleIntersection{segment " << intersection.segment_start_mm.transpose()
            << " to " << intersection.segment_end_mm.transpose() << " mm, a in ["
            << intersection.a_min_distance_mm << ", " << intersection.a_max_distance_mm
            << "], b in [" << intersection.b_min_distance_mm << ", "
            << intersection.b_max_distance_mm << "] mm}";
}

}  // namespace palletlab::cad
