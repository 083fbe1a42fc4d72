#include "cad/polygon_triangulation.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace palletlab::cad {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

// Proper crossing of the open segments pq and ab (touching at end points does not count).
bool SegmentsCross(const Eigen::Vector2d& p,
                   const Eigen::Vector2d& q,
                   const Eigen::Vector2d& a,
                   const Eigen::Vector2d& b) {
  const double d1 = Cross(p, q, a);
  const double d2 = Cross(p, q, b);
  const double d3 = Cross(a, b, p);
  const double d4 = Cross(a, b, q);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 &&
         d4 != 0;
}

// True when direction `d` from ring vertex `v` (with neighbours `prev`, `next`, interior on the
// left of prev → v → next) points into the interior.
bool PointsInside(const Eigen::Vector2d& prev,
                  const Eigen::Vector2d& v,
                  const Eigen::Vector2d& next,
                  const Eigen::Vector2d& d) {
  const Eigen::Vector2d target = v + d;
  if (Cross(prev, v, next) >= 0) {  // convex corner: inside both edges
    return Cross(prev, v, target) > 0 && Cross(v, next, target) > 0;
  }
  // Reflex corner: outside the complementary convex wedge.
  return !(Cross(prev, v, target) <= 0 && Cross(v, next, target) <= 0);
}

bool InTriangleOrOnEdge(const Eigen::Vector2d& p,
                        const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b,
                        const Eigen::Vector2d& c) {
  return Cross(a, b, p) >= 0 && Cross(b, c, p) >= 0 && Cross(c, a, p) >= 0;
}

// Splices `hole` into `ring` through the shortest bridge that stays inside the region: it crosses
// no edge of the ring or of the holes still to be spliced and leaves both end points into the
// interior.
void SpliceHole(const std::vector<Eigen::Vector2d>& pts,
                const std::vector<int>& hole,
                const std::vector<std::vector<int>>& pending,
                std::vector<int>& ring) {
  const auto crosses_any = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    const auto crosses_ring = [&](const std::vector<int>& r) {
      for (size_t k = 0; k < r.size(); ++k) {
        if (SegmentsCross(p, q, pts[r[k]], pts[r[(k + 1) % r.size()]])) return true;
      }
      return false;
    };
    if (crosses_ring(ring) || crosses_ring(hole)) return true;
    return std::any_of(pending.begin(), pending.end(), crosses_ring);
  };
  double best = std::numeric_limits<double>::infinity();
  int best_ring = -1;
  int best_hole = -1;
  const int n = static_cast<int>(ring.size());
  const int m = static_cast<int>(hole.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = pts[ring[i]];
    for (int j = 0; j < m; ++j) {
      const Eigen::Vector2d& b = pts[hole[j]];
      const double length = (b - a).squaredNorm();
      if (length >= best || length == 0.0) continue;
      if (!PointsInside(pts[ring[(i + n - 1) % n]], a, pts[ring[(i + 1) % n]], b - a)) continue;
      if (!PointsInside(pts[hole[(j + m - 1) % m]], b, pts[hole[(j + 1) % m]], a - b)) continue;
      if (crosses_any(a, b)) continue;
      best = length;
      best_ring = i;
      best_hole = j;
    }
  }
  if (best_ring < 0) {
    throw std::runtime_error("cad/polygon_triangulation.cpp: no bridge found to a hole");
  }
  // ring[0..i], hole[j..j+m] (back to hole[j]), ring[i], ring[i+1..].
  std::vector<int> spliced(ring.begin(), ring.begin() + best_ring + 1);
  for (int k = 0; k <= m; ++k) spliced.push_back(hole[(best_hole + k) % m]);
  spliced.push_back(ring[best_ring]);
  spliced.insert(spliced.end(), ring.begin() + best_ring + 1, ring.end());
  ring = std::move(spliced);
}

}  // namespace

double TwiceSignedArea(const std::vector<Eigen::Vector2d>& points_mm,
                       const std::vector<int>& ring) {
  double area = 0.0;
  for (size_t k = 0; k < ring.size(); ++k) {
    const Eigen::Vector2d& a = points_mm[ring[k]];
    const Eigen::Vector2d& b = points_mm[ring[(k + 1) % ring.size()]];
    area += a.x() * b.y() - a.y() * b.x();
  }
  return area;
}

std::vector<Eigen::Vector3i> TriangulatePolygon(const std::vector<Eigen::Vector2d>& points_mm,
                                                const std::vector<int>& outer,
                                                const std::vector<std::vector<int>>& holes) {
  const auto check_ring = [&](const std::vector<int>& ring, bool counter_clockwise) {
    if (ring.size() < 3) {
      throw std::invalid_argument(
          "cad/polygon_triangulation.cpp: a ring has fewer than 3 vertices");
    }
    for (int index : ring) {
      if (index < 0 || index >= static_cast<int>(points_mm.size())) {
        throw std::invalid_argument("cad/polygon_triangulation.cpp: ring index out of range");
      }
    }
    if ((TwiceSignedArea(points_mm, ring) > 0) != counter_clockwise) {
      throw std::invalid_argument(std::string("cad/polygon_triangulation.cpp: ") +
                                  (counter_clockwise ? "outer ring must be counter-clockwise"
                                                     : "hole rings must be clockwise"));
    }
  };
  check_ring(outer, true);
  for (const auto& hole : holes) check_ring(hole, false);

  // Splice the holes in, the one reaching farthest in +x first (as Eberly does), so that earlier
  // bridges rarely block later ones.
  std::vector<std::vector<int>> pending = holes;
  std::sort(pending.begin(), pending.end(), [&](const auto& a, const auto& b) {
    const auto max_x = [&](const std::vector<int>& r) {
      double x = -std::numeric_limits<double>::infinity();
      for (int i : r) x = std::max(x, points_mm[i].x());
      return x;
    };
    return max_x(a) > max_x(b);
  });
  std::vector<int> ring = outer;
  while (!pending.empty()) {
    const std::vector<int> hole = pending.front();
    pending.erase(pending.begin());
    SpliceHole(points_mm, hole, pending, ring);
  }

  // Ear clipping on the (weakly simple) spliced ring. Bridge vertices occur twice; a vertex with
  // the same index as a corner of the candidate ear is not an obstacle.
  std::vector<Eigen::Vector3i> triangles;
  triangles.reserve(ring.size());
  size_t misses = 0;
  size_t i = 0;
  while (ring.size() > 3) {
    const size_t n = ring.size();
    i %= n;
    const int a = ring[(i + n - 1) % n];
    const int v = ring[i];
    const int b = ring[(i + 1) % n];
    bool is_ear = Cross(points_mm[a], points_mm[v], points_mm[b]) > 0;
    for (size_t k = 0; is_ear && k < n; ++k) {
      const int p = ring[k];
      if (p == a || p == v || p == b) continue;
      if (InTriangleOrOnEdge(points_mm[p], points_mm[a], points_mm[v], points_mm[b])) {
        is_ear = false;
      }
    }
    if (is_ear) {
      triangles.emplace_back(a, v, b);
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
      misses = 0;
    } else {
      ++i;
      if (++misses > n) {
        throw std::runtime_error(
            "cad/polygon_triangulation.cpp: no ear left (self-intersecting "
            "or degenerate polygon)");
      }
    }
  }
  if (Cross(points_mm[ring[0]], points_mm[ring[1]], points_mm[ring[2]]) <= 0) {
    throw std::runtime_error("cad/polygon_triangulation.cpp: last triangle is degenerate");
  }
  triangles.emplace_back(ring[0], ring[1], ring[2]);
  return triangles;
}

}  // namespace palletlab::cad
