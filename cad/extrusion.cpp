#include "cad/extrusion.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cad/polygon_triangulation.h"

namespace palletlab::cad {
namespace {

void CheckLoop(const SectionLoop& loop, const std::string& field) {
  if (loop.IsCircle()) {
    if (!(loop.radius_mm > 0.0)) {
      throw std::invalid_argument("cad/extrusion.cpp: ExtrusionOptions." + field +
                                  ".radius_mm must be > 0 for a circle");
    }
    return;
  }
  const size_t n = loop.polygon_mm.size();
  if (n < 3) {
    throw std::invalid_argument("cad/extrusion.cpp: ExtrusionOptions." + field +
                                ".polygon_mm needs at least 3 corners");
  }
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = loop.polygon_mm[(k + n - 1) % n];
    const Eigen::Vector2d& b = loop.polygon_mm[k];
    const Eigen::Vector2d& c = loop.polygon_mm[(k + 1) % n];
    const Eigen::Vector2d u = b - a;
    const Eigen::Vector2d v = c - b;
    if (std::abs(u.x() * v.y() - u.y() * v.x()) <= 1e-9 * u.norm() * v.norm()) {
      throw std::invalid_argument("cad/extrusion.cpp: ExtrusionOptions." + field +
                                  ".polygon_mm has a repeated or collinear corner at index " +
                                  std::to_string(k));
    }
  }
}

// The loop's vertices in the xy-plane, counter-clockwise when `counter_clockwise`.
std::vector<Eigen::Vector2d> LoopVertices(const SectionLoop& loop,
                                          double max_sagitta_mm,
                                          bool counter_clockwise) {
  std::vector<Eigen::Vector2d> vertices;
  if (loop.IsCircle()) {
    const int n = CircleSegments(loop.radius_mm, max_sagitta_mm);
    for (int k = 0; k < n; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / n;
      vertices.push_back(loop.centre_mm +
                         loop.radius_mm * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    }
  } else {
    vertices = loop.polygon_mm;
  }
  double twice_area = 0.0;
  for (size_t k = 0; k < vertices.size(); ++k) {
    const Eigen::Vector2d& a = vertices[k];
    const Eigen::Vector2d& b = vertices[(k + 1) % vertices.size()];
    twice_area += a.x() * b.y() - a.y() * b.x();
  }
  if ((twice_area > 0) != counter_clockwise) std::reverse(vertices.begin(), vertices.end());
  return vertices;
}

}  // namespace

void ExtrusionOptions::Check() const {
  CheckLoop(outer, "outer");
  for (size_t h = 0; h < holes.size(); ++h) CheckLoop(holes[h], "holes[" + std::to_string(h) + "]");
  if (!(height_mm > 0.0)) {
    throw std::invalid_argument("cad/extrusion.cpp: ExtrusionOptions.height_mm must be > 0");
  }
  if (!(max_sagitta_mm > 0.0)) {
    throw std::invalid_argument("cad/extrusion.cpp: ExtrusionOptions.max_sagitta_mm must be > 0");
  }
}

double SectionLoopArea(const SectionLoop& loop) {
  if (loop.IsCircle()) return std::numbers::pi * loop.radius_mm * loop.radius_mm;
  double twice_area = 0.0;
  const auto& p = loop.polygon_mm;
  for (size_t k = 0; k < p.size(); ++k) {
    twice_area += p[k].x() * p[(k + 1) % p.size()].y() - p[k].y() * p[(k + 1) % p.size()].x();
  }
  return 0.5 * std::abs(twice_area);
}

GeneratedSolid Extrude(const ExtrusionOptions& options) {
  options.Check();
  // Section points: the outer loop counter-clockwise, holes clockwise, so that "interior on the
  // left" holds for every loop and one wall rule serves them all.
  std::vector<Eigen::Vector2d> section;
  std::vector<std::vector<int>> rings;
  std::vector<const SectionLoop*> loops;
  const auto add_loop = [&](const SectionLoop& loop, bool counter_clockwise) {
    std::vector<int> ring;
    for (const Eigen::Vector2d& p : LoopVertices(loop, options.max_sagitta_mm, counter_clockwise)) {
      ring.push_back(static_cast<int>(section.size()));
      section.push_back(p);
    }
    rings.push_back(std::move(ring));
    loops.push_back(&loop);
  };
  add_loop(options.outer, true);
  for (const SectionLoop& hole : options.holes) add_loop(hole, false);

  GeneratedSolid solid;
  TriangleMesh& mesh = solid.mesh;
  const int n = static_cast<int>(section.size());
  // Vertex i is section point i at z = 0, vertex n + i the same point at z = height.
  for (const double z : {0.0, options.height_mm}) {
    for (const Eigen::Vector2d& p : section) mesh.vertices_mm.emplace_back(p.x(), p.y(), z);
  }
  const std::vector<Eigen::Vector3i> cap = TriangulatePolygon(
      section, rings.front(), std::vector<std::vector<int>>(rings.begin() + 1, rings.end()));
  for (const Eigen::Vector3i& t : cap) {
    mesh.triangles.emplace_back(t[0] + n, t[1] + n, t[2] + n);  // top, seen from +z: CCW
    mesh.triangles.emplace_back(t[0], t[2], t[1]);              // bottom, seen from −z: CCW
  }
  // Walls: for a boundary step a → b with the interior on its left, the outward side is on the
  // right, so (a, b, b_top) is counter-clockwise seen from outside.
  for (const std::vector<int>& ring : rings) {
    for (size_t k = 0; k < ring.size(); ++k) {
      const int a = ring[k];
      const int b = ring[(k + 1) % ring.size()];
      mesh.triangles.emplace_back(a, b, b + n);
      mesh.triangles.emplace_back(a, b + n, a + n);
    }
  }

  // Exact features.
  WireframeModel& wire = solid.wireframe;
  for (size_t r = 0; r < rings.size(); ++r) {
    const SectionLoop& loop = *loops[r];
    if (loop.IsCircle()) {
      for (const double z : {0.0, options.height_mm}) {
        wire.circles.push_back(
            Circle3d{.centre_mm = Eigen::Vector3d(loop.centre_mm.x(), loop.centre_mm.y(), z),
                     .normal = Eigen::Vector3d::UnitZ(),
                     .radius_mm = loop.radius_mm});
      }
      continue;
    }
    const int first = static_cast<int>(wire.vertices_mm.size());
    const int corners = static_cast<int>(rings[r].size());
    for (int k = 0; k < corners; ++k) wire.vertices_mm.push_back(mesh.vertices_mm[rings[r][k]]);
    for (int k = 0; k < corners; ++k) {
      wire.vertices_mm.push_back(mesh.vertices_mm[rings[r][k] + n]);
    }
    for (int k = 0; k < corners; ++k) {
      const int next = (k + 1) % corners;
      wire.edges.push_back({.start = first + k, .end = first + next});  // bottom
      wire.edges.push_back({.start = first + corners + k, .end = first + corners + next});  // top
      wire.edges.push_back({.start = first + k, .end = first + corners + k});  // vertical
    }
  }

  double area = SectionLoopArea(options.outer);
  for (const SectionLoop& hole : options.holes) area -= SectionLoopArea(hole);
  solid.exact_volume_mm3 = area * options.height_mm;
  return solid;
}

std::ostream& operator<<(std::ostream& os, const SectionLoop& loop) {
  if (loop.IsCircle()) {
    return os << "SectionLoop{circle centre_mm=(" << loop.centre_mm.transpose()
              << "), radius_mm=" << loop.radius_mm << "}";
  }
  return os << "SectionLoop{polygon with " << loop.polygon_mm.size() << " corners}";
}

}  // namespace palletlab::cad
