#include "cad/convex_hull.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace palletlab::cad {

void ConvexHullOptions::Check() const {
  if (!(coplanar_tolerance_mm > 0.0) || !std::isfinite(coplanar_tolerance_mm)) {
    throw std::invalid_argument(
        "ConvexHullOptions::coplanar_tolerance_mm must be positive and finite");
  }
}

namespace {

// A triangle of the growing hull. neighbour[k] lies across the edge (v[k], v[(k+1)%3]).
struct Facet {
  std::array<int, 3> v{};
  std::array<int, 3> neighbour{-1, -1, -1};
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double offset = 0.0;
  std::vector<int> outside;  // points more than eps above the plane, assigned to this facet
  bool alive = true;
};

class Quickhull {
 public:
  Quickhull(const std::vector<Eigen::Vector3d>& points, double eps) : points_(points), eps_(eps) {}

  std::vector<Facet> Run() {
    InitialSimplex();
    std::vector<int> pending;
    for (int f = 0; f < static_cast<int>(facets_.size()); ++f) pending.push_back(f);
    while (!pending.empty()) {
      const int f = pending.back();
      pending.pop_back();
      if (!facets_[f].alive || facets_[f].outside.empty()) continue;
      AddPoint(f, pending);
    }
    return facets_;
  }

 private:
  double Distance(const Facet& f, int p) const { return f.normal.dot(points_[p]) - f.offset; }

  int MakeFacet(int a, int b, int c) {
    Facet f;
    f.v = {a, b, c};
    const Eigen::Vector3d n = (points_[b] - points_[a]).cross(points_[c] - points_[a]);
    f.normal = n.normalized();
    f.offset = f.normal.dot(points_[a]);
    facets_.push_back(std::move(f));
    return static_cast<int>(facets_.size()) - 1;
  }

  void InitialSimplex() {
    const int n = static_cast<int>(points_.size());
    if (n < 4) throw std::invalid_argument("ComputeConvexHull: fewer than four points");
    // Extreme points along the axes; the farthest pair of them seeds the simplex.
    std::vector<int> extremes;
    for (int axis = 0; axis < 3; ++axis) {
      int lo = 0;
      int hi = 0;
      for (int i = 1; i < n; ++i) {
        if (points_[i][axis] < points_[lo][axis]) lo = i;
        if (points_[i][axis] > points_[hi][axis]) hi = i;
      }
      extremes.push_back(lo);
      extremes.push_back(hi);
    }
    int a = extremes[0];
    int b = extremes[1];
    for (int i : extremes) {
      for (int j : extremes) {
        if ((points_[i] - points_[j]).squaredNorm() > (points_[a] - points_[b]).squaredNorm()) {
          a = i;
          b = j;
        }
      }
    }
    const Eigen::Vector3d ab = (points_[b] - points_[a]).normalized();
    int c = -1;
    double best = eps_;
    for (int i = 0; i < n; ++i) {
      const double d = (points_[i] - points_[a]).cross(ab).norm();
      if (d > best) {
        best = d;
        c = i;
      }
    }
    if (c < 0) throw std::invalid_argument("ComputeConvexHull: the points are collinear");
    const Eigen::Vector3d normal =
        (points_[b] - points_[a]).cross(points_[c] - points_[a]).normalized();
    int d = -1;
    best = eps_;
    for (int i = 0; i < n; ++i) {
      const double distance = std::abs(normal.dot(points_[i] - points_[a]));
      if (distance > best) {
        best = distance;
        d = i;
      }
    }
    if (d < 0) throw std::invalid_argument("ComputeConvexHull: the points are coplanar");
    // Orient (a, b, c) so that d lies below it; the other three facets follow.
    if (normal.dot(points_[d] - points_[a]) > 0.0) std::swap(b, c);
    MakeFacet(a, b, c);
    MakeFacet(a, d, b);
    MakeFacet(b, d, c);
    MakeFacet(c, d, a);
    LinkByEdges({0, 1, 2, 3});
    for (int i = 0; i < n; ++i) {
      if (i == a || i == b || i == c || i == d) continue;
      Assign(i, {0, 1, 2, 3});
    }
  }

  // Sets the neighbours of `facets` among themselves from shared (reversed) edges.
  void LinkByEdges(const std::vector<int>& facets) {
    std::map<std::pair<int, int>, int> owner;
    for (int f : facets) {
      for (int k = 0; k < 3; ++k) owner[{facets_[f].v[k], facets_[f].v[(k + 1) % 3]}] = f;
    }
    for (int f : facets) {
      for (int k = 0; k < 3; ++k) {
        facets_[f].neighbour[k] = owner.at({facets_[f].v[(k + 1) % 3], facets_[f].v[k]});
      }
    }
  }

  // Gives point p to the first candidate facet it lies above; drops it when inside all.
  void Assign(int p, const std::vector<int>& candidates) {
    for (int f : candidates) {
      if (Distance(facets_[f], p) > eps_) {
        facets_[f].outside.push_back(p);
        return;
      }
    }
  }

  void AddPoint(int seed, std::vector<int>& pending) {
    // The farthest outside point of the seed facet is certainly a hull vertex.
    const std::vector<int>& outside = facets_[seed].outside;
    const int apex = *std::max_element(outside.begin(), outside.end(), [&](int p, int q) {
      return Distance(facets_[seed], p) < Distance(facets_[seed], q);
    });
    // Visible facets: connected region around the seed that the apex lies above.
    std::vector<int> visible{seed};
    std::vector<char> is_visible(facets_.size(), 0);
    is_visible[seed] = 1;
    for (size_t i = 0; i < visible.size(); ++i) {
      for (int g : facets_[visible[i]].neighbour) {
        if (!is_visible[g] && Distance(facets_[g], apex) > eps_) {
          is_visible[g] = 1;
          visible.push_back(g);
        }
      }
    }
    // Horizon edges (visible facet, hidden neighbour) become new facets with the apex.
    std::vector<int> created;
    std::unordered_map<int, int> starting_at;  // horizon start vertex -> new facet
    std::unordered_map<int, int> ending_at;    // horizon end vertex -> new facet
    for (int f : visible) {
      for (int k = 0; k < 3; ++k) {
        const int g = facets_[f].neighbour[k];
        if (is_visible[g]) continue;
        const int a = facets_[f].v[k];
        const int b = facets_[f].v[(k + 1) % 3];
        const int h = MakeFacet(a, b, apex);
        facets_[h].neighbour[0] = g;
        for (int m = 0; m < 3; ++m) {
          if (facets_[g].neighbour[m] == f) facets_[g].neighbour[m] = h;
        }
        starting_at[a] = h;
        ending_at[b] = h;
        created.push_back(h);
      }
    }
    for (int h : created) {
      // Facet (a, b, apex): across (b, apex) is the facet starting at b, across (apex, a) the
      // one ending at a.
      facets_[h].neighbour[1] = starting_at.at(facets_[h].v[1]);
      facets_[h].neighbour[2] = ending_at.at(facets_[h].v[0]);
    }
    for (int f : visible) {
      facets_[f].alive = false;
      for (int p : facets_[f].outside) {
        if (p != apex) Assign(p, created);
      }
      facets_[f].outside.clear();
      facets_[f].outside.shrink_to_fit();
    }
    pending.insert(pending.end(), created.begin(), created.end());
  }

  const std::vector<Eigen::Vector3d>& points_;
  const double eps_;
  std::vector<Facet> facets_;
};

double DistanceToLine(const Eigen::Vector3d& p,
                      const Eigen::Vector3d& a,
                      const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

}  // namespace

ConvexHull ComputeConvexHull(const ConvexHullOptions& options,
                             const std::vector<Eigen::Vector3d>& points_mm) {
  options.Check();
  double scale = 0.0;
  for (const Eigen::Vector3d& p : points_mm) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  const double eps = std::max(options.coplanar_tolerance_mm,
                              64.0 * std::numeric_limits<double>::epsilon() * scale);
  std::vector<Facet> facets = Quickhull(points_mm, eps).Run();

  // Merge coplanar facets by region growing from the largest: a neighbour joins when all its
  // corners lie within eps of the seed's plane, so merging cannot drift along a curved surface.
  std::vector<int> order;
  std::vector<double> area(facets.size(), 0.0);
  for (int f = 0; f < static_cast<int>(facets.size()); ++f) {
    if (!facets[f].alive) continue;
    order.push_back(f);
    const auto& v = facets[f].v;
    area[f] = (points_mm[v[1]] - points_mm[v[0]]).cross(points_mm[v[2]] - points_mm[v[0]]).norm();
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return area[a] > area[b]; });
  std::vector<int> group(facets.size(), -1);
  std::vector<std::vector<int>> groups;
  for (int seed : order) {
    if (group[seed] >= 0) continue;
    const int id = static_cast<int>(groups.size());
    groups.push_back({seed});
    group[seed] = id;
    const Facet& s = facets[seed];
    for (size_t i = 0; i < groups[id].size(); ++i) {
      for (int g : facets[groups[id][i]].neighbour) {
        if (group[g] >= 0 || facets[g].normal.dot(s.normal) <= 0.0) continue;
        bool coplanar = true;
        for (int p : facets[g].v)
          coplanar &= std::abs(s.normal.dot(points_mm[p]) - s.offset) <= eps;
        if (!coplanar) continue;
        group[g] = id;
        groups[id].push_back(g);
      }
    }
  }

  // Boundary loop of each group, with corners on straight edges removed.
  std::vector<std::vector<int>> loops;
  for (const std::vector<int>& members : groups) {
    std::unordered_map<int, int> next;
    for (int f : members) {
      for (int k = 0; k < 3; ++k) {
        if (group[facets[f].neighbour[k]] == group[f]) continue;
        if (!next.emplace(facets[f].v[k], facets[f].v[(k + 1) % 3]).second) {
          throw std::runtime_error("ComputeConvexHull: a merged face is pinched at a vertex");
        }
      }
    }
    std::vector<int> loop{next.begin()->first};
    while (static_cast<int>(loop.size()) <= static_cast<int>(next.size())) {
      const int following = next.at(loop.back());
      if (following == loop.front()) break;
      loop.push_back(following);
    }
    if (loop.size() != next.size()) {
      throw std::runtime_error("ComputeConvexHull: a merged face has more than one boundary");
    }
    for (bool removed = true; removed && loop.size() > 3;) {
      removed = false;
      for (size_t k = 0; k < loop.size() && loop.size() > 3; ++k) {
        const Eigen::Vector3d& a = points_mm[loop[(k + loop.size() - 1) % loop.size()]];
        const Eigen::Vector3d& b = points_mm[loop[k]];
        const Eigen::Vector3d& c = points_mm[loop[(k + 1) % loop.size()]];
        if (DistanceToLine(b, a, c) <= eps && (b - a).dot(c - b) > 0.0) {
          loop.erase(loop.begin() + static_cast<std::ptrdiff_t>(k));
          removed = true;
        }
      }
    }
    loops.push_back(std::move(loop));
  }

  ConvexHull hull;
  std::unordered_map<int, int> hull_index;
  for (const std::vector<int>& loop : loops) {
    for (int p : loop) {
      if (hull_index.emplace(p, static_cast<int>(hull.vertices_mm.size())).second) {
        hull.vertices_mm.push_back(points_mm[p]);
        hull.source_indices.push_back(p);
      }
    }
  }
  std::map<std::pair<int, int>, int> edge_owner;
  for (const std::vector<int>& loop : loops) {
    ConvexHullFace face;
    for (int p : loop) face.vertex_indices.push_back(hull_index.at(p));
    // Newell's normal: robust for polygons with many nearly collinear corners.
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();
    const Eigen::Vector3d origin = hull.vertices_mm[face.vertex_indices[0]];
    for (size_t k = 1; k + 1 < face.vertex_indices.size(); ++k) {
      newell += (hull.vertices_mm[face.vertex_indices[k]] - origin)
                    .cross(hull.vertices_mm[face.vertex_indices[k + 1]] - origin);
    }
    face.normal = newell.normalized();
    face.offset_mm = -std::numeric_limits<double>::infinity();
    for (int v : face.vertex_indices) {
      face.offset_mm = std::max(face.offset_mm, face.normal.dot(hull.vertices_mm[v]));
    }
    const int id = static_cast<int>(hull.faces.size());
    for (size_t k = 0; k < face.vertex_indices.size(); ++k) {
      edge_owner[{face.vertex_indices[k],
                  face.vertex_indices[(k + 1) % face.vertex_indices.size()]}] = id;
    }
    hull.faces.push_back(std::move(face));
  }
  for (ConvexHullFace& face : hull.faces) {
    const size_t n = face.vertex_indices.size();
    for (size_t k = 0; k < n; ++k) {
      const auto it = edge_owner.find({face.vertex_indices[(k + 1) % n], face.vertex_indices[k]});
      if (it == edge_owner.end()) {
        throw std::runtime_error("ComputeConvexHull: the merged faces do not close up");
      }
      face.neighbour_faces.push_back(it->second);
    }
  }
  return hull;
}

double FaceArea(const ConvexHull& hull, int face_index) {
  const ConvexHullFace& face = hull.faces.at(face_index);
  const Eigen::Vector3d& origin = hull.vertices_mm[face.vertex_indices[0]];
  double area = 0.0;
  for (size_t k = 1; k + 1 < face.vertex_indices.size(); ++k) {
    area += 0.5 * (hull.vertices_mm[face.vertex_indices[k]] - origin)
                      .cross(hull.vertices_mm[face.vertex_indices[k + 1]] - origin)
                      .dot(face.normal);
  }
  return area;
}

std::ostream& operator<<(std::ostream& os, const ConvexHullFace& face) {
  os << "ConvexHullFace{vertices=[";
  for (size_t k = 0; k < face.vertex_indices.size(); ++k) {
    os << (k ? " " : "") << face.vertex_indices[k];
  }
  return os << "], normal=(" << face.normal.transpose() << "), offset_mm=" << face.offset_mm << "}";
}

std::ostream& operator<<(std::ostream& os, const ConvexHull& hull) {
  return os << "ConvexHull{" << hull.vertices_mm.size() << " vertices, " << hull.faces.size()
            << " faces}";
}

}  // namespace palletlab::cad
