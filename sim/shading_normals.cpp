#include "sim/shading_normals.h"

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>

namespace palletlab::sim {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Unit normal and the three corner angles of a triangle; nothing usable when degenerate.
struct Face {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  std::array<double, 3> angle{};
  bool usable = false;
};

Face FaceOf(const cad::TriangleMesh& mesh, const Eigen::Vector3i& triangle) {
  Face face;
  const int n = static_cast<int>(mesh.vertices_mm.size());
  if ((triangle.array() < 0).any() || (triangle.array() >= n).any()) return face;
  const std::array<Eigen::Vector3d, 3> p = {
      mesh.vertices_mm[triangle[0]], mesh.vertices_mm[triangle[1]], mesh.vertices_mm[triangle[2]]};
  const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
  if (!(cross.norm() > 0.0) || !cross.allFinite()) return face;
  face.normal = cross.normalized();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d a = p[(k + 1) % 3] - p[k];
    const Eigen::Vector3d b = p[(k + 2) % 3] - p[k];
    face.angle[k] = std::atan2(a.cross(b).norm(), a.dot(b));
  }
  face.usable = true;
  return face;
}

}  // namespace

std::vector<CornerNormals> SmoothCornerNormals(const cad::TriangleMesh& mesh,
                                               double crease_angle_rad) {
  if (!(crease_angle_rad >= 0.0 && crease_angle_rad <= std::numbers::pi)) {
    throw std::invalid_argument("SmoothCornerNormals: crease angle must lie in [0, pi]");
  }
  const double min_cos = std::cos(crease_angle_rad);
  std::vector<Face> faces;
  faces.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& triangle : mesh.triangles) faces.push_back(FaceOf(mesh, triangle));

  // The corners around each vertex position: (triangle, corner).
  std::map<std::array<double, 3>, int> position_index;
  std::vector<std::vector<std::pair<int, int>>> around;
  std::vector<std::array<int, 3>> corner_position(mesh.triangles.size(), {-1, -1, -1});
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (!faces[t].usable) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = mesh.vertices_mm[mesh.triangles[t][k]];
      const auto [it, added] =
          position_index.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, around.size());
      if (added) around.emplace_back();
      around[it->second].emplace_back(static_cast<int>(t), k);
      corner_position[t][k] = it->second;
    }
  }

  std::vector<CornerNormals> normals(mesh.triangles.size(),
                                     CornerNormals{Eigen::Vector3f::Constant(kNaN),
                                                   Eigen::Vector3f::Constant(kNaN),
                                                   Eigen::Vector3f::Constant(kNaN)});
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (!faces[t].usable) continue;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const auto& [other, corner] : around[corner_position[t][k]]) {
        if (faces[other].normal.dot(faces[t].normal) >= min_cos)
          sum += faces[other].angle[corner] * faces[other].normal;
      }
      // The triangle itself is always among them, so the sum is near its normal, never zero
      // unless its angle there is.
      normals[t][k] = (sum.norm() > 0.0 ? sum.normalized() : faces[t].normal).cast<float>();
    }
  }
  return normals;
}

Eigen::Vector3f InterpolatedNormal(const CornerNormals& corners, float u, float v) {
  const Eigen::Vector3f n = (1.0f - u - v) * corners[0] + u * corners[1] + v * corners[2];
  const float length = n.norm();
  return length > 0.0f ? Eigen::Vector3f(n / length) : Eigen::Vector3f::Constant(kNaN);
}

}  // namespace palletlab::sim
