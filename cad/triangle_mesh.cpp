#include "cad/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace palletlab::cad {

AxisAlignedBox BoundingBox(const TriangleMesh& mesh) {
  if (mesh.vertices_mm.empty()) {
    throw std::invalid_argument("BoundingBox: the mesh has no vertices");
  }
  AxisAlignedBox box{mesh.vertices_mm.front(), mesh.vertices_mm.front()};
  for (const Eigen::Vector3d& v : mesh.vertices_mm) {
    box.min_mm = box.min_mm.cwiseMin(v);
    box.max_mm = box.max_mm.cwiseMax(v);
  }
  return box;
}

double SurfaceArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_mm[t[0]];
    area += 0.5 * (mesh.vertices_mm[t[1]] - a).cross(mesh.vertices_mm[t[2]] - a).norm();
  }
  return area;
}

// Volume and first moment from the tetrahedra each triangle spans with a reference point; the
// reference is the first vertex rather than the origin so that far-from-origin meshes keep
// their precision.
namespace {
struct Moments {
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
};

Moments SolidMoments(const TriangleMesh& mesh) {
  Moments m;
  if (mesh.vertices_mm.empty()) return m;
  const Eigen::Vector3d origin = mesh.vertices_mm.front();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices_mm[t[0]] - origin;
    const Eigen::Vector3d b = mesh.vertices_mm[t[1]] - origin;
    const Eigen::Vector3d c = mesh.vertices_mm[t[2]] - origin;
    const double v = a.dot(b.cross(c)) / 6.0;
    m.volume += v;
    m.first += v * (a + b + c) / 4.0;
  }
  m.first += m.volume * origin;
  return m;
}
}  // namespace

double Volume(const TriangleMesh& mesh) { return SolidMoments(mesh).volume; }

Eigen::Vector3d CentreOfMass(const TriangleMesh& mesh) {
  const Moments m = SolidMoments(mesh);
  if (!(m.volume > 0.0)) {
    throw std::invalid_argument("CentreOfMass: the mesh encloses no positive volume");
  }
  return m.first / m.volume;
}

double Diameter(const TriangleMesh& mesh) {
  double best_sq = 0.0;
  const auto& v = mesh.vertices_mm;
  for (size_t i = 0; i < v.size(); ++i) {
    for (size_t j = i + 1; j < v.size(); ++j) {
      best_sq = std::max(best_sq, (v[i] - v[j]).squaredNorm());
    }
  }
  return std::sqrt(best_sq);
}

Eigen::Vector3d TriangleNormal(const TriangleMesh& mesh, int index) {
  const Eigen::Vector3i& t = mesh.triangles.at(index);
  const Eigen::Vector3d& a = mesh.vertices_mm[t[0]];
  const Eigen::Vector3d n = (mesh.vertices_mm[t[1]] - a).cross(mesh.vertices_mm[t[2]] - a);
  const double length = n.norm();
  return length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
}

TriangleMesh Transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& target_from_part) {
  TriangleMesh out = mesh;
  for (Eigen::Vector3d& v : out.vertices_mm) v = target_from_part * v;
  return out;
}

void Append(const TriangleMesh& other, TriangleMesh& mesh) {
  const int offset = static_cast<int>(mesh.vertices_mm.size());
  mesh.vertices_mm.insert(
      mesh.vertices_mm.end(), other.vertices_mm.begin(), other.vertices_mm.end());
  for (const Eigen::Vector3i& t : other.triangles) {
    mesh.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  }
}

bool IsClosedManifold(const TriangleMesh& mesh) {
  // Each directed edge must occur once and its reverse once.
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (++directed[{t[k], t[(k + 1) % 3]}] > 1) return false;
    }
  }
  for (const auto& [edge, count] : directed) {
    if (!directed.contains({edge.second, edge.first})) return false;
  }
  return !mesh.triangles.empty();
}

std::ostream& operator<<(std::ostream& os, const TriangleMesh& mesh) {
  return os << "TriangleMesh{" << mesh.vertices_mm.size() << " vertices, " << mesh.triangles.size()
            << " triangles}";
}

std::ostream& operator<<(std::ostream& os, const AxisAlignedBox& box) {
  return os << "AxisAlignedBox{min_mm=(" << box.min_mm.transpose() << "), max_mm=("
            << box.max_mm.transpose() << ")}";
}

}  // namespace palletlab::cad
