#include "cad/voxel_solid.h"

#include <array>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>

namespace palletlab::cad {
namespace {

using Lattice = std::tuple<int, int, int>;

Lattice Key(const Eigen::Vector3i& p) { return {p.x(), p.y(), p.z()}; }

// The 24 proper rotations of the cube: signed permutation matrices with determinant +1.
std::vector<Eigen::Matrix3i> CubeRotations() {
  std::vector<Eigen::Matrix3i> rotations;
  std::array<int, 3> perm{0, 1, 2};
  do {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3i m = Eigen::Matrix3i::Zero();
      for (int row = 0; row < 3; ++row) m(row, perm[row]) = (signs >> row & 1) ? -1 : 1;
      if (m.cast<double>().determinant() > 0) rotations.push_back(m);
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  // Identity first (std::next_permutation starts at the identity permutation, signs 0).
  return rotations;
}

}  // namespace

void VoxelSolidOptions::Check() const {
  if (cells.empty()) {
    throw std::invalid_argument("cad/voxel_solid.cpp: VoxelSolidOptions.cells is empty");
  }
  if (!(cell_size_mm > 0.0)) {
    throw std::invalid_argument("cad/voxel_solid.cpp: VoxelSolidOptions.cell_size_mm must be > 0");
  }
  std::set<Lattice> occupied;
  for (const Eigen::Vector3i& c : cells) {
    if (!occupied.insert(Key(c)).second) {
      throw std::invalid_argument("cad/voxel_solid.cpp: VoxelSolidOptions.cells has a repeat");
    }
  }
  // Face-connected: flood fill from the first cell.
  std::set<Lattice> reached{Key(cells.front())};
  std::vector<Eigen::Vector3i> frontier{cells.front()};
  while (!frontier.empty()) {
    const Eigen::Vector3i c = frontier.back();
    frontier.pop_back();
    for (int axis = 0; axis < 3; ++axis) {
      for (const int step : {-1, 1}) {
        const Eigen::Vector3i d = c + step * Eigen::Vector3i::Unit(axis);
        if (occupied.contains(Key(d)) && reached.insert(Key(d)).second) frontier.push_back(d);
      }
    }
  }
  if (reached.size() != occupied.size()) {
    throw std::invalid_argument(
        "cad/voxel_solid.cpp: VoxelSolidOptions.cells are not face-connected");
  }
}

GeneratedSolid BuildVoxelSolid(const VoxelSolidOptions& options) {
  options.Check();
  std::set<Lattice> occupied;
  for (const Eigen::Vector3i& c : options.cells) occupied.insert(Key(c));
  const auto filled = [&](const Eigen::Vector3i& c) { return occupied.contains(Key(c)); };

  GeneratedSolid solid;
  TriangleMesh& mesh = solid.mesh;
  std::map<Lattice, int> vertex_of;
  const auto vertex = [&](const Eigen::Vector3i& p) {
    const auto [it, inserted] =
        vertex_of.emplace(Key(p), static_cast<int>(mesh.vertices_mm.size()));
    if (inserted) mesh.vertices_mm.push_back(options.cell_size_mm * p.cast<double>());
    return it->second;
  };
  // Boundary squares. For axis d with u, v the next axes cyclically (e_u × e_v = e_d), the square
  // (0, e_u, e_u + e_v, e_v) is counter-clockwise seen from +d.
  for (const Eigen::Vector3i& c : options.cells) {
    for (int d = 0; d < 3; ++d) {
      const Eigen::Vector3i eu = Eigen::Vector3i::Unit((d + 1) % 3);
      const Eigen::Vector3i ev = Eigen::Vector3i::Unit((d + 2) % 3);
      const Eigen::Vector3i ed = Eigen::Vector3i::Unit(d);
      for (const bool positive : {false, true}) {
        if (filled(c + (positive ? ed : Eigen::Vector3i(-ed)))) continue;
        const Eigen::Vector3i base = positive ? Eigen::Vector3i(c + ed) : c;
        const std::array<int, 4> q{
            vertex(base), vertex(base + eu), vertex(base + eu + ev), vertex(base + ev)};
        if (positive) {
          mesh.triangles.emplace_back(q[0], q[1], q[2]);
          mesh.triangles.emplace_back(q[0], q[2], q[3]);
        } else {
          mesh.triangles.emplace_back(q[0], q[2], q[1]);
          mesh.triangles.emplace_back(q[0], q[3], q[2]);
        }
      }
    }
  }

  // Crease unit segments: lattice edge from p along axis a, with the four cells around it.
  std::set<std::pair<Lattice, int>> creases;  // (start point, axis)
  for (const auto& [key, index] : vertex_of) {
    const Eigen::Vector3i p(std::get<0>(key), std::get<1>(key), std::get<2>(key));
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3i eu = Eigen::Vector3i::Unit((a + 1) % 3);
      const Eigen::Vector3i ev = Eigen::Vector3i::Unit((a + 2) % 3);
      const bool c00 = filled(p - eu - ev);
      const bool c10 = filled(p - ev);
      const bool c01 = filled(p - eu);
      const bool c11 = filled(p);
      const int count = c00 + c10 + c01 + c11;
      if (count == 2 && c00 == c11) {
        throw std::invalid_argument(
            "cad/voxel_solid.cpp: VoxelSolidOptions.cells has two cells sharing only an edge");
      }
      if (count == 1 || count == 3) creases.insert({key, a});
    }
  }
  // Incident crease directions at each lattice point: (axis, ±1).
  std::map<Lattice, std::vector<std::pair<int, int>>> incident;
  for (const auto& [key, a] : creases) {
    const Eigen::Vector3i p(std::get<0>(key), std::get<1>(key), std::get<2>(key));
    incident[key].push_back({a, +1});
    incident[Key(p + Eigen::Vector3i::Unit(a))].push_back({a, -1});
  }
  // A graph vertex wherever the crease set does anything but pass straight through.
  const auto is_graph_vertex = [&](const Lattice& key) {
    const auto& dirs = incident.at(key);
    return !(dirs.size() == 2 && dirs[0].first == dirs[1].first);
  };
  WireframeModel& wire = solid.wireframe;
  std::map<Lattice, int> wire_vertex;
  const auto wire_index = [&](const Lattice& key) {
    const auto [it, inserted] = wire_vertex.emplace(key, static_cast<int>(wire.vertices_mm.size()));
    if (inserted) wire.vertices_mm.push_back(mesh.vertices_mm[vertex_of.at(key)]);
    return it->second;
  };
  for (const auto& [key, dirs] : incident) {
    if (!is_graph_vertex(key)) continue;
    for (const auto& [a, sign] : dirs) {
      if (sign < 0) continue;  // each straight edge is traced from its lower end only
      Eigen::Vector3i q(std::get<0>(key), std::get<1>(key), std::get<2>(key));
      do {
        q += Eigen::Vector3i::Unit(a);
      } while (!is_graph_vertex(Key(q)));
      wire.edges.push_back({.start = wire_index(key), .end = wire_index(Key(q))});
    }
  }

  // Symmetries about the bounding-box centre, in doubled lattice coordinates to stay integral.
  Eigen::Vector3i lo = options.cells.front();
  Eigen::Vector3i hi = lo;
  for (const Eigen::Vector3i& c : options.cells) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  const Eigen::Vector3i centre2 = lo + hi + Eigen::Vector3i::Ones();
  const Eigen::Vector3d centre_mm = 0.5 * options.cell_size_mm * centre2.cast<double>();
  std::set<Lattice> centres2;
  for (const Eigen::Vector3i& c : options.cells)
    centres2.insert(Key(2 * c + Eigen::Vector3i::Ones()));
  wire.symmetries.discrete.clear();
  for (const Eigen::Matrix3i& r : CubeRotations()) {
    bool maps = true;
    for (const Eigen::Vector3i& c : options.cells) {
      const Eigen::Vector3i c2 = 2 * c + Eigen::Vector3i::Ones();
      if (!centres2.contains(Key(r * (c2 - centre2) + centre2))) {
        maps = false;
        break;
      }
    }
    if (!maps) continue;
    Eigen::Isometry3d s = Eigen::Isometry3d::Identity();
    s.linear() = r.cast<double>();
    s.translation() = centre_mm - s.linear() * centre_mm;
    wire.symmetries.discrete.push_back(s);
  }
  solid.exact_volume_mm3 = static_cast<double>(options.cells.size()) * options.cell_size_mm *
                           options.cell_size_mm * options.cell_size_mm;
  return solid;
}

}  // namespace palletlab::cad
