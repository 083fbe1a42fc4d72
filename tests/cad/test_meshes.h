// Closed, outward-wound test meshes with shared vertices (cad/triangle_mesh.h conventions) for the
// feature-extraction and symmetry tests, built here so those tests do not depend on the part
// catalogue. Circles are tessellated with n segments whose vertices lie on the exact circle.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <vector>

#include "cad/triangle_mesh.h"

namespace palletlab::cad::test_meshes {

inline void AddTriangle(TriangleMesh& mesh, int a, int b, int c) {
  mesh.triangles.emplace_back(a, b, c);
}

// Quad a b c d, counter-clockwise seen from outside.
inline void AddQuad(TriangleMesh& mesh, int a, int b, int c, int d) {
  AddTriangle(mesh, a, b, c);
  AddTriangle(mesh, a, c, d);
}

inline int AddVertex(TriangleMesh& mesh, const Eigen::Vector3d& p) {
  mesh.vertices_mm.push_back(p);
  return static_cast<int>(mesh.vertices_mm.size()) - 1;
}

// Points on a circle of `radius_mm` about the z axis at height z, counter-clockwise from +x.
inline std::vector<Eigen::Vector3d> Ring(double radius_mm, double z_mm, int segments) {
  std::vector<Eigen::Vector3d> ring;
  for (int i = 0; i < segments; ++i) {
    const double angle = 2.0 * std::numbers::pi * i / segments;
    ring.emplace_back(radius_mm * std::cos(angle), radius_mm * std::sin(angle), z_mm);
  }
  return ring;
}

// The prism over the polygon `profile` (counter-clockwise seen from +z, star-shaped about vertex
// `apex`, which fans the caps), from z = 0 to z = height_mm.
inline TriangleMesh Prism(const std::vector<Eigen::Vector2d>& profile,
                          double height_mm,
                          int apex = 0) {
  TriangleMesh mesh;
  const int n = static_cast<int>(profile.size());
  for (const Eigen::Vector2d& p : profile) AddVertex(mesh, {p.x(), p.y(), 0.0});
  for (const Eigen::Vector2d& p : profile) AddVertex(mesh, {p.x(), p.y(), height_mm});
  for (int k = 1; k + 1 < n; ++k) {
    const int i = (apex + k) % n;
    const int j = (apex + k + 1) % n;
    AddTriangle(mesh, apex, j, i);              // bottom, seen from -z
    AddTriangle(mesh, n + apex, n + i, n + j);  // top
  }
  for (int i = 0; i < n; ++i) AddQuad(mesh, i, (i + 1) % n, n + (i + 1) % n, n + i);
  return mesh;
}

// Box [-x/2, x/2] × [-y/2, y/2] × [-z/2, z/2].
inline TriangleMesh Box(const Eigen::Vector3d& size_mm) {
  TriangleMesh mesh = Prism({{-size_mm.x() / 2, -size_mm.y() / 2},
                             {size_mm.x() / 2, -size_mm.y() / 2},
                             {size_mm.x() / 2, size_mm.y() / 2},
                             {-size_mm.x() / 2, size_mm.y() / 2}},
                            size_mm.z());
  for (Eigen::Vector3d& v : mesh.vertices_mm) v.z() -= size_mm.z() / 2;
  return mesh;
}

// L profile: legs `leg_x_mm` along x and `leg_y_mm` along y, of width `width_mm`, outer corner
// at the origin; prism of `height_mm`. The reflex vertex (index 3) sees every other one.
inline std::vector<Eigen::Vector2d> LProfile(double leg_x_mm, double leg_y_mm, double width_mm) {
  return {{0, 0},
          {leg_x_mm, 0},
          {leg_x_mm, width_mm},
          {width_mm, width_mm},
          {width_mm, leg_y_mm},
          {0, leg_y_mm}};
}

// Stack of coaxial cylinders about z from z = 0: radius_mm[k] over height_mm[k], each circle with
// `segments` segments; caps fanned from their centres, the steps are flat annuli.
inline TriangleMesh SteppedCylinder(const std::vector<double>& radius_mm,
                                    const std::vector<double>& height_mm,
                                    int segments) {
  TriangleMesh mesh;
  const int n = segments;
  auto add_ring = [&](double r, double z) {
    const int first = static_cast<int>(mesh.vertices_mm.size());
    for (const Eigen::Vector3d& p : Ring(r, z, n)) AddVertex(mesh, p);
    return first;
  };
  const int bottom_centre = AddVertex(mesh, {0, 0, 0});
  double z = 0.0;
  int previous_ring = add_ring(radius_mm.front(), 0.0);
  for (int i = 0; i < n; ++i)
    AddTriangle(mesh, bottom_centre, previous_ring + (i + 1) % n, previous_ring + i);
  for (size_t k = 0; k < radius_mm.size(); ++k) {
    if (k > 0) {  // step annulus between the previous radius and this one, facing ±z
      const int ring = add_ring(radius_mm[k], z);
      const bool up = radius_mm[k] < radius_mm[k - 1];
      for (int i = 0; i < n; ++i) {
        const int j = (i + 1) % n;
        if (up) {
          AddQuad(mesh, previous_ring + i, previous_ring + j, ring + j, ring + i);
        } else {
          AddQuad(mesh, previous_ring + j, previous_ring + i, ring + i, ring + j);
        }
      }
      previous_ring = ring;
    }
    z += height_mm[k];
    const int ring = add_ring(radius_mm[k], z);
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      AddQuad(mesh, previous_ring + i, previous_ring + j, ring + j, ring + i);
    }
    previous_ring = ring;
  }
  const int top_centre = AddVertex(mesh, {0, 0, z});
  for (int i = 0; i < n; ++i)
    AddTriangle(mesh, top_centre, previous_ring + i, previous_ring + (i + 1) % n);
  return mesh;
}

inline TriangleMesh Cylinder(double radius_mm, double height_mm, int segments) {
  return SteppedCylinder({radius_mm}, {height_mm}, segments);
}

// Regular hexagonal prism about z (corners at circumradius `corner_radius_mm`, one on +x), from
// z = 0 to `height_mm`, with a through-bore of `bore_radius_mm` in `segments` segments (a multiple
// of 6). Each hexagon side is split into segments/6 collinear pieces so the caps are annuli of
// quads; the split points are extra degree-2 vertices on straight creases.
inline TriangleMesh HexPrismWithBore(double corner_radius_mm,
                                     double bore_radius_mm,
                                     double height_mm,
                                     int segments) {
  TriangleMesh mesh;
  const int n = segments;
  const int per_side = n / 6;
  std::vector<Eigen::Vector3d> outer;
  for (int side = 0; side < 6; ++side) {
    const double a0 = std::numbers::pi / 3.0 * side;
    const double a1 = std::numbers::pi / 3.0 * (side + 1);
    const Eigen::Vector3d c0(corner_radius_mm * std::cos(a0), corner_radius_mm * std::sin(a0), 0);
    const Eigen::Vector3d c1(corner_radius_mm * std::cos(a1), corner_radius_mm * std::sin(a1), 0);
    for (int k = 0; k < per_side; ++k) outer.push_back(c0 + (c1 - c0) * k / per_side);
  }
  const std::vector<Eigen::Vector3d> inner = Ring(bore_radius_mm, 0.0, n);
  const Eigen::Vector3d up(0, 0, height_mm);
  const int ob = static_cast<int>(mesh.vertices_mm.size());
  for (const Eigen::Vector3d& p : outer) AddVertex(mesh, p);
  const int ot = ob + n;
  for (const Eigen::Vector3d& p : outer) AddVertex(mesh, p + up);
  const int ib = ot + n;
  for (const Eigen::Vector3d& p : inner) AddVertex(mesh, p);
  const int it = ib + n;
  for (const Eigen::Vector3d& p : inner) AddVertex(mesh, p + up);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    AddQuad(mesh, ob + i, ob + j, ot + j, ot + i);  // outer wall, facing out
    AddQuad(mesh, ib + j, ib + i, it + i, it + j);  // bore wall, facing the axis
    AddQuad(mesh, ot + i, ot + j, it + j, it + i);  // top annulus, facing +z
    AddQuad(mesh, ob + j, ob + i, ib + i, ib + j);  // bottom annulus, facing -z
  }
  return mesh;
}

// The same triangles with three vertices of their own each (as STL files store them).
inline TriangleMesh TriangleSoup(const TriangleMesh& mesh) {
  TriangleMesh soup;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const int first = static_cast<int>(soup.vertices_mm.size());
    for (int k = 0; k < 3; ++k) soup.vertices_mm.push_back(mesh.vertices_mm[t(k)]);
    soup.triangles.emplace_back(first, first + 1, first + 2);
  }
  return soup;
}

// A UV sphere about the origin: poles on ±z, `rings` bands of latitude, `segments` of longitude.
inline TriangleMesh UvSphere(double radius_mm, int rings, int segments) {
  TriangleMesh mesh;
  mesh.vertices_mm.push_back({0, 0, radius_mm});
  for (int i = 1; i < rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * std::numbers::pi * j / segments;
      mesh.vertices_mm.push_back(radius_mm * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                             std::sin(theta) * std::sin(phi),
                                                             std::cos(theta)));
    }
  }
  mesh.vertices_mm.push_back({0, 0, -radius_mm});
  const int south = static_cast<int>(mesh.vertices_mm.size()) - 1;
  const auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    mesh.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  return mesh;
}

}  // namespace palletlab::cad::test_meshes
