#include "cad/mesh_repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace palletlab::cad {
namespace {

// Hash of a vertex key (three 64-bit words); unordered_map keeps merging O(n).
struct KeyHash {
  std::size_t operator()(const std::array<std::int64_t, 3>& key) const {
    std::uint64_t h = 1469598103934665603ull;
    for (const std::int64_t word : key) {
      h ^= static_cast<std::uint64_t>(word) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    return static_cast<std::size_t>(h);
  }
};

// Key under which coincident vertices collide: the bit pattern (tolerance 0, with -0 folded onto
// +0) or the grid cell of size `tolerance`.
std::array<std::int64_t, 3> VertexKey(const Eigen::Vector3d& v, double tolerance) {
  std::array<std::int64_t, 3> key{};
  for (int i = 0; i < 3; ++i) {
    if (tolerance > 0.0) {
      key[i] = static_cast<std::int64_t>(std::llround(v[i] / tolerance));
    } else {
      const double c = v[i] == 0.0 ? 0.0 : v[i];
      std::memcpy(&key[i], &c, sizeof(c));
    }
  }
  return key;
}

std::string Plural(int count, const std::string& noun) {
  if (count == 1) return "1 " + noun;
  const bool vertex = noun.size() >= 6 && noun.compare(noun.size() - 6, 6, "vertex") == 0;
  return std::to_string(count) + " " +
         (vertex ? noun.substr(0, noun.size() - 2) + "ices" : noun + "s");
}

}  // namespace

void MeshRepairOptions::Check() const {
  if (!(merge_tolerance_mm >= 0.0) || !std::isfinite(merge_tolerance_mm)) {
    throw std::invalid_argument("MeshRepairOptions: merge_tolerance_mm must be finite and >= 0");
  }
  if (!(degenerate_relative_area >= 0.0) || degenerate_relative_area >= 1.0) {
    throw std::invalid_argument("MeshRepairOptions: degenerate_relative_area must be in [0, 1)");
  }
}

MeshEdgeReport AnalyseEdges(const TriangleMesh& mesh) {
  // Per undirected edge: how many triangles use it, and the net direction count (+1 for a→b with
  // a < b, -1 for b→a); a consistently wound manifold edge has count 2 and net 0.
  struct EdgeUse {
    int count = 0;
    int net_direction = 0;
  };
  std::unordered_map<std::uint64_t, EdgeUse> uses;
  uses.reserve(mesh.triangles.size() * 2);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int i = 0; i < 3; ++i) {
      const int a = t[i];
      const int b = t[(i + 1) % 3];
      const auto lo = static_cast<std::uint64_t>(std::min(a, b));
      const auto hi = static_cast<std::uint64_t>(std::max(a, b));
      EdgeUse& use = uses[(lo << 32) | hi];
      ++use.count;
      use.net_direction += a < b ? 1 : -1;
    }
  }
  MeshEdgeReport report;
  for (const auto& [key, use] : uses) {
    if (use.count == 1) {
      ++report.boundary_edges;
    } else if (use.count > 2) {
      ++report.non_manifold_edges;
    } else if (use.net_direction != 0) {
      ++report.inconsistently_wound_edges;
    }
  }
  return report;
}

MeshRepairResult RepairMesh(const MeshRepairOptions& options, const TriangleMesh& mesh) {
  options.Check();
  MeshRepairResult result;
  const int vertex_count = static_cast<int>(mesh.vertices_mm.size());

  // 1. Merge coincident finite vertices; non-finite ones map to -1.
  std::vector<int> merged_index(mesh.vertices_mm.size(), -1);
  std::vector<Eigen::Vector3d> merged_vertices;
  merged_vertices.reserve(mesh.vertices_mm.size());
  std::unordered_map<std::array<std::int64_t, 3>, int, KeyHash> first_with_key;
  first_with_key.reserve(mesh.vertices_mm.size());
  int non_finite_vertices = 0;
  for (int i = 0; i < vertex_count; ++i) {
    const Eigen::Vector3d& v = mesh.vertices_mm[i];
    if (!v.allFinite()) {
      ++non_finite_vertices;
      continue;
    }
    const auto [it, inserted] = first_with_key.try_emplace(
        VertexKey(v, options.merge_tolerance_mm), static_cast<int>(merged_vertices.size()));
    if (inserted) merged_vertices.push_back(v);
    merged_index[i] = it->second;
  }
  result.merged_vertices =
      vertex_count - non_finite_vertices - static_cast<int>(merged_vertices.size());

  // 2. Keep the triangles that are in range, finite and not degenerate.
  std::vector<Eigen::Vector3i> kept;
  kept.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if ((t.array() < 0).any() || (t.array() >= vertex_count).any()) {
      ++result.out_of_range_triangles;
      continue;
    }
    const Eigen::Vector3i m(merged_index[t[0]], merged_index[t[1]], merged_index[t[2]]);
    if ((m.array() < 0).any()) {
      ++result.non_finite_triangles;
      continue;
    }
    if (m[0] == m[1] || m[1] == m[2] || m[0] == m[2]) {
      ++result.degenerate_triangles;
      continue;
    }
    const Eigen::Vector3d& a = merged_vertices[m[0]];
    const Eigen::Vector3d& b = merged_vertices[m[1]];
    const Eigen::Vector3d& c = merged_vertices[m[2]];
    const double twice_area = (b - a).cross(c - a).norm();
    const double longest_sq =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    // Also catches overflow to infinity in the cross product of huge (finite) coordinates.
    if (!(twice_area > options.degenerate_relative_area * longest_sq) ||
        !std::isfinite(twice_area)) {
      ++result.degenerate_triangles;
      continue;
    }
    kept.push_back(m);
  }

  // 3. Drop unused vertices and renumber.
  if (options.remove_unused_vertices) {
    std::vector<int> new_index(merged_vertices.size(), -1);
    for (Eigen::Vector3i& t : kept) {
      for (int i = 0; i < 3; ++i) {
        int& slot = new_index[t[i]];
        if (slot < 0) {
          slot = static_cast<int>(result.mesh.vertices_mm.size());
          result.mesh.vertices_mm.push_back(merged_vertices[t[i]]);
        }
        t[i] = slot;
      }
    }
    result.unused_vertices =
        static_cast<int>(merged_vertices.size() - result.mesh.vertices_mm.size());
  } else {
    result.mesh.vertices_mm = std::move(merged_vertices);
  }
  result.mesh.triangles = std::move(kept);
  result.edges = AnalyseEdges(result.mesh);

  // 4. Describe what was done and found.
  if (result.merged_vertices > 0) {
    result.repairs.push_back(
        "merged " + Plural(result.merged_vertices, "duplicate vertex") +
        (options.merge_tolerance_mm > 0.0
             ? " (tolerance " + std::to_string(options.merge_tolerance_mm) + " mm)"
             : " (identical coordinates)"));
  }
  if (non_finite_vertices > 0) {
    result.repairs.push_back("ignored " + Plural(non_finite_vertices, "vertex") +
                             " with NaN or infinite coordinates");
  }
  if (result.out_of_range_triangles > 0) {
    result.repairs.push_back("dropped " + Plural(result.out_of_range_triangles, "triangle") +
                             " with an out-of-range vertex index");
  }
  if (result.non_finite_triangles > 0) {
    result.repairs.push_back("dropped " + Plural(result.non_finite_triangles, "triangle") +
                             " using a NaN or infinite vertex");
  }
  if (result.degenerate_triangles > 0) {
    result.repairs.push_back("dropped " + Plural(result.degenerate_triangles, "triangle") +
                             " of zero area (degenerate)");
  }
  if (result.unused_vertices > 0) {
    result.repairs.push_back("removed " + Plural(result.unused_vertices, "unused vertex"));
  }
  if (result.edges.non_manifold_edges > 0) {
    result.repairs.push_back("found " +
                             Plural(result.edges.non_manifold_edges, "non-manifold edge") +
                             " (shared by 3+ triangles; kept as is)");
  }
  if (result.edges.boundary_edges > 0) {
    result.repairs.push_back("found " + Plural(result.edges.boundary_edges, "boundary edge") +
                             " (mesh is not closed; kept as is)");
  }
  if (result.edges.inconsistently_wound_edges > 0) {
    result.repairs.push_back("found " + Plural(result.edges.inconsistently_wound_edges, "edge") +
                             " with inconsistent winding (kept as is)");
  }
  return result;
}

std::ostream& operator<<(std::ostream& os, const MeshEdgeReport& report) {
  return os << "MeshEdgeReport{boundary_edges=" << report.boundary_edges
            << ", non_manifold_edges=" << report.non_manifold_edges
            << ", inconsistently_wound_edges=" << report.inconsistently_wound_edges << "}";
}

std::ostream& operator<<(std::ostream& os, const MeshRepairResult& result) {
  os << "MeshRepairResult{" << result.mesh << ", merged_vertices=" << result.merged_vertices
     << ", unused_vertices=" << result.unused_vertices
     << ", out_of_range_triangles=" << result.out_of_range_triangles
     << ", non_finite_triangles=" << result.non_finite_triangles
     << ", degenerate_triangles=" << result.degenerate_triangles << ", " << result.edges << "}";
  return os;
}

}  // namespace palletlab::cad
