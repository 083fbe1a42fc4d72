// Property checks shared by the cad generator and catalogue tests: do a solid's exact features lie
// on its mesh's creases (and every crease on a feature), do its symmetries map the mesh and the
// features onto themselves. Each returns a gtest AssertionResult that says what failed.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <utility>
#include <vector>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"

namespace palletlab::testing {

// A mesh edge and the angle between the normals of its two triangles, rad.
struct MeshEdge {
  int a = 0;
  int b = 0;
  double dihedral_rad = 0.0;
};

inline std::vector<MeshEdge> MeshEdges(const cad::TriangleMesh& mesh) {
  std::map<std::pair<int, int>, std::vector<int>> faces;
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.triangles[t][k];
      const int b = mesh.triangles[t][(k + 1) % 3];
      faces[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  }
  std::vector<MeshEdge> edges;
  for (const auto& [key, ts] : faces) {
    double angle = 0.0;
    if (ts.size() == 2) {
      const double c = cad::TriangleNormal(mesh, ts[0]).dot(cad::TriangleNormal(mesh, ts[1]));
      angle = std::acos(std::clamp(c, -1.0, 1.0));
    }
    edges.push_back({key.first, key.second, angle});
  }
  return edges;
}

// Distance from p to segment ab, and the parameter of its foot.
inline double SegmentDistance(const Eigen::Vector3d& p,
                              const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b,
                              double* t_out = nullptr) {
  const Eigen::Vector3d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  if (t_out != nullptr) *t_out = t;
  return (a + t * d - p).norm();
}

inline bool OnCircle(const Eigen::Vector3d& p, const cad::Circle3d& c, double tolerance) {
  const Eigen::Vector3d d = p - c.centre_mm;
  const double height = d.dot(c.normal);
  const double radial = (d - height * c.normal).norm();
  return std::abs(height) <= tolerance && std::abs(radial - c.radius_mm) <= tolerance;
}

// Every non-seam wireframe edge is covered exactly by mesh creases (dihedral above
// `min_crease_rad`) lying on it; every seam by smooth mesh edges; every crease of the mesh lies on
// a wireframe edge or is a chord of a circle; every circle carries at least `min_circle_vertices`
// mesh vertices.
inline ::testing::AssertionResult FeaturesMatchCreases(const cad::TriangleMesh& mesh,
                                                       const cad::WireframeModel& wire,
                                                       double min_crease_rad,
                                                       int min_circle_vertices,
                                                       double tolerance_mm) {
  const std::vector<MeshEdge> edges = MeshEdges(mesh);
  const auto& v = mesh.vertices_mm;
  for (size_t e = 0; e < wire.edges.size(); ++e) {
    const Eigen::Vector3d& a = wire.vertices_mm[wire.edges[e].start];
    const Eigen::Vector3d& b = wire.vertices_mm[wire.edges[e].end];
    double covered = 0.0;
    for (const MeshEdge& m : edges) {
      if (SegmentDistance(v[m.a], a, b) > tolerance_mm ||
          SegmentDistance(v[m.b], a, b) > tolerance_mm) {
        continue;
      }
      const bool crease = m.dihedral_rad > min_crease_rad;
      if (crease == wire.edges[e].seam) {
        return ::testing::AssertionFailure()
               << "edge " << e << " (" << a.transpose() << ") -> (" << b.transpose() << ")"
               << (wire.edges[e].seam ? " is a seam but lies on a crease"
                                      : " lies on a smooth edge")
               << " (dihedral " << m.dihedral_rad << " rad)";
      }
      covered += (v[m.b] - v[m.a]).norm();
    }
    if (std::abs(covered - (b - a).norm()) > tolerance_mm) {
      return ::testing::AssertionFailure()
             << "edge " << e << " of length " << (b - a).norm() << " mm is covered by " << covered
             << " mm of mesh edges";
    }
  }
  for (const MeshEdge& m : edges) {
    if (m.dihedral_rad <= min_crease_rad) continue;
    const bool on_edge =
        std::any_of(wire.edges.begin(), wire.edges.end(), [&](const cad::WireframeEdge& e) {
          return !e.seam &&
                 SegmentDistance(v[m.a], wire.vertices_mm[e.start], wire.vertices_mm[e.end]) <=
                     tolerance_mm &&
                 SegmentDistance(v[m.b], wire.vertices_mm[e.start], wire.vertices_mm[e.end]) <=
                     tolerance_mm;
        });
    const bool on_circle =
        std::any_of(wire.circles.begin(), wire.circles.end(), [&](const cad::Circle3d& c) {
          return OnCircle(v[m.a], c, tolerance_mm) && OnCircle(v[m.b], c, tolerance_mm);
        });
    if (!on_edge && !on_circle) {
      return ::testing::AssertionFailure()
             << "crease (" << v[m.a].transpose() << ") -> (" << v[m.b].transpose()
             << ") with dihedral " << m.dihedral_rad << " rad is on no feature";
    }
  }
  for (size_t c = 0; c < wire.circles.size(); ++c) {
    const long count = std::count_if(v.begin(), v.end(), [&](const Eigen::Vector3d& p) {
      return OnCircle(p, wire.circles[c], tolerance_mm);
    });
    if (count < min_circle_vertices) {
      return ::testing::AssertionFailure() << "circle " << c << " " << wire.circles[c]
                                           << " has only " << count << " mesh vertices on it";
    }
  }
  return ::testing::AssertionSuccess();
}

// `part_from_part` maps every mesh vertex to within `tolerance_mm` of a mesh vertex.
inline bool MapsVerticesOntoThemselves(const cad::TriangleMesh& mesh,
                                       const Eigen::Isometry3d& part_from_part,
                                       double tolerance_mm) {
  std::vector<Eigen::Vector3d> sorted = mesh.vertices_mm;
  std::sort(
      sorted.begin(), sorted.end(), [](const auto& p, const auto& q) { return p.x() < q.x(); });
  for (const Eigen::Vector3d& p : mesh.vertices_mm) {
    const Eigen::Vector3d q = part_from_part * p;
    auto it = std::lower_bound(
        sorted.begin(), sorted.end(), q.x() - tolerance_mm, [](const Eigen::Vector3d& s, double x) {
          return s.x() < x;
        });
    bool found = false;
    for (; it != sorted.end() && it->x() <= q.x() + tolerance_mm; ++it) {
      if ((*it - q).norm() <= tolerance_mm) {
        found = true;
        break;
      }
    }
    if (!found) return false;
  }
  return true;
}

// `part_from_part` maps every wireframe edge (seams included) onto an edge and every circle onto
// a circle.
inline bool MapsFeaturesOntoThemselves(const cad::WireframeModel& wire,
                                       const Eigen::Isometry3d& part_from_part,
                                       double tolerance_mm) {
  const auto& v = wire.vertices_mm;
  for (const cad::WireframeEdge& e : wire.edges) {
    const Eigen::Vector3d a = part_from_part * v[e.start];
    const Eigen::Vector3d b = part_from_part * v[e.end];
    const bool found =
        std::any_of(wire.edges.begin(), wire.edges.end(), [&](const cad::WireframeEdge& f) {
          return f.seam == e.seam && (((v[f.start] - a).norm() <= tolerance_mm &&
                                       (v[f.end] - b).norm() <= tolerance_mm) ||
                                      ((v[f.start] - b).norm() <= tolerance_mm &&
                                       (v[f.end] - a).norm() <= tolerance_mm));
        });
    if (!found) return false;
  }
  for (const cad::Circle3d& c : wire.circles) {
    const Eigen::Vector3d centre = part_from_part * c.centre_mm;
    const Eigen::Vector3d normal = part_from_part.linear() * c.normal;
    const bool found =
        std::any_of(wire.circles.begin(), wire.circles.end(), [&](const cad::Circle3d& d) {
          return (d.centre_mm - centre).norm() <= tolerance_mm &&
                 std::abs(d.radius_mm - c.radius_mm) <= tolerance_mm &&
                 std::abs(std::abs(d.normal.dot(normal)) - 1.0) <= 1e-12;
        });
    if (!found) return false;
  }
  return true;
}

// Rotation by `angle_rad` about a continuous symmetry's axis.
inline Eigen::Isometry3d AboutAxis(const cad::ContinuousSymmetry& s, double angle_rad) {
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  r.linear() = Eigen::AngleAxisd(angle_rad, s.axis).toRotationMatrix();
  r.translation() = s.offset_mm - r.linear() * s.offset_mm;
  return r;
}

// Rotations a part's symmetry group is checked to be complete against: the 24 rotations of the
// cube and the dihedral group of order 24 about z (multiples of 30°, with and without the flip
// about x), all about the origin.
inline std::vector<Eigen::Isometry3d> CandidateRotations() {
  std::vector<Eigen::Isometry3d> out;
  std::vector<int> perm{0, 1, 2};
  do {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
      for (int row = 0; row < 3; ++row) m(row, perm[row]) = (signs >> row & 1) ? -1.0 : 1.0;
      if (m.determinant() < 0) continue;
      Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
      r.linear() = m;
      out.push_back(r);
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  for (int k = 0; k < 12; ++k) {
    for (const bool flip : {false, true}) {
      Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
      r.linear() = Eigen::AngleAxisd(std::numbers::pi * k / 6.0, Eigen::Vector3d::UnitZ())
                       .toRotationMatrix();
      if (flip)
        r.linear() =
            Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix() *
            r.linear();
      out.push_back(r);
    }
  }
  // The bisector flip of an equal-legged L in the xz-plane.
  Eigen::Isometry3d bisector = Eigen::Isometry3d::Identity();
  bisector.linear() =
      Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d(1, 0, 1).normalized()).toRotationMatrix();
  out.push_back(bisector);
  return out;
}

inline bool SameIsometry(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tolerance) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() <= tolerance;
}

}  // namespace palletlab::testing
