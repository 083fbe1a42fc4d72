#include "recog/matcher_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <vector>

#include "cad/triangle_intersection.h"

namespace palletlab::recog {
namespace {

// Whether every connected shell of a closed mesh encloses a positive signed volume, i.e. is wound
// outwards. The whole mesh's volume is not enough: a small inside-out shell next to a large
// correct one would pass, and culling by facing would drop its real occluders. A cavity (an
// inward-wound shell inside the solid, which culling would handle correctly) fails this too; such
// a model only loses the speed-up. Hand-written: neither cad/ nor Eigen labels mesh components,
// and a union-find over the vertex indices is a few lines.
bool EveryShellWoundOutward(const cad::TriangleMesh& mesh) {
  std::vector<int> parent(mesh.vertices_mm.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&parent](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Eigen::Vector3i& t : mesh.triangles) {
    parent[root(t[1])] = root(t[0]);
    parent[root(t[2])] = root(t[0]);
  }
  std::vector<double> six_volume(parent.size(), 0.0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    six_volume[root(t[0])] +=
        mesh.vertices_mm[t[0]].dot(mesh.vertices_mm[t[1]].cross(mesh.vertices_mm[t[2]]));
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!(six_volume[root(t[0])] > 0.0)) return false;
  }
  return true;
}

// Whether a ray from the axis point `origin` outwards along `direction` meets the mesh at
// `radius_mm` (within the tessellation's chord error) on a face whose outward normal points away
// from the axis: an outer (convex) surface, not a bore. A bore has no silhouette line: the ray
// from a camera outside it that touches its surface runs through the wall just before (the
// points of a tangent lie outside the circle it touches), so the generator is always hidden.
bool OuterMeshSurfaceAt(const cad::TriangleMesh& mesh,
                        const Eigen::Vector3d& origin,
                        const Eigen::Vector3d& direction,
                        double radius_mm) {
  const double tolerance = 0.05 + 0.02 * radius_mm;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& v = mesh.triangles[t];
    const std::optional<double> hit = cad::RayTriangleHit(
        origin,
        direction,
        {mesh.vertices_mm[v[0]], mesh.vertices_mm[v[1]], mesh.vertices_mm[v[2]]});
    if (hit && std::abs(*hit - radius_mm) < tolerance &&
        cad::TriangleNormal(mesh, static_cast<int>(t)).dot(direction) > 0.0) {
      return true;
    }
  }
  return false;
}

// The cylinders between coaxial circles of equal radius on a continuous symmetry axis: each
// circle with the next one of the same radius along the axis, kept when the mesh has its outer
// surface half-way between them in three directions.
std::vector<ModelCylinder> FindCylinders(const cad::WireframeModel& wireframe,
                                         const cad::TriangleMesh& mesh) {
  std::vector<ModelCylinder> cylinders;
  if (mesh.triangles.empty()) return cylinders;
  for (const cad::ContinuousSymmetry& symmetry : wireframe.symmetries.continuous) {
    const Eigen::Vector3d k = symmetry.axis.normalized();
    const auto on_axis = [&](const cad::Circle3d& c) {
      return c.normal.normalized().cross(k).norm() < 1e-6 &&
             (c.centre_mm - symmetry.offset_mm).cross(k).norm() < 1e-6;
    };
    for (size_t i = 0; i < wireframe.circles.size(); ++i) {
      const cad::Circle3d& a = wireframe.circles[i];
      if (!on_axis(a)) continue;
      const double za = k.dot(a.centre_mm - symmetry.offset_mm);
      int next = -1;
      double next_z = 0.0;
      for (size_t j = 0; j < wireframe.circles.size(); ++j) {
        const cad::Circle3d& b = wireframe.circles[j];
        if (j == i || !on_axis(b) || std::abs(b.radius_mm - a.radius_mm) > 1e-6 * a.radius_mm)
          continue;
        const double zb = k.dot(b.centre_mm - symmetry.offset_mm);
        if (zb > za + 1e-6 && (next < 0 || zb < next_z)) {
          next = static_cast<int>(j);
          next_z = zb;
        }
      }
      if (next < 0) continue;
      const Eigen::Vector3d middle = a.centre_mm + 0.5 * (next_z - za) * k;
      const Eigen::Vector3d u = k.unitOrthogonal();
      const Eigen::Vector3d w = k.cross(u);
      bool surface = true;
      for (const double angle : {0.1, 2.2, 4.3}) {
        surface =
            surface && OuterMeshSurfaceAt(
                           mesh, middle, std::cos(angle) * u + std::sin(angle) * w, a.radius_mm);
      }
      if (surface) cylinders.push_back({a.centre_mm, k, next_z - za, a.radius_mm});
    }
  }
  // One surface split by a circle of its own radius (e.g. the end of a bore inside it) is one
  // cylinder: its silhouette line runs over the whole length.
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < cylinders.size() && !merged; ++i) {
      for (size_t j = 0; j < cylinders.size() && !merged; ++j) {
        ModelCylinder& a = cylinders[i];
        const ModelCylinder& b = cylinders[j];
        if (i == j || std::abs(a.radius_mm - b.radius_mm) > 1e-6 * a.radius_mm ||
            a.axis.dot(b.axis) < 1.0 - 1e-6 ||
            (a.start_mm + a.length_mm * a.axis - b.start_mm).norm() > 1e-3) {
          continue;
        }
        a.length_mm += b.length_mm;
        cylinders.erase(cylinders.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
      }
    }
  }
  return cylinders;
}

}  // namespace

std::optional<std::array<ModelLine, 2>> CylinderLimbs(const ModelCylinder& cylinder,
                                                      const Eigen::Vector3d& camera_in_part) {
  const Eigen::Vector3d offset = camera_in_part - cylinder.start_mm;
  const Eigen::Vector3d across = offset - offset.dot(cylinder.axis) * cylinder.axis;
  const double distance = across.norm();
  if (distance <= cylinder.radius_mm) return std::nullopt;
  const Eigen::Vector3d d = across / distance;
  const Eigen::Vector3d e = cylinder.axis.cross(d);
  // The tangent points: cos φ = R / D from the axis towards the camera.
  const double cosine = cylinder.radius_mm / distance;
  const double sine = std::sqrt(1.0 - cosine * cosine);
  std::array<ModelLine, 2> limbs;
  for (int k = 0; k < 2; ++k) {
    const double side = k == 0 ? -1.0 : 1.0;
    ModelLine& line = limbs[k];
    line.edge = -1;
    line.start_vertex = -1;
    line.end_vertex = -1;
    line.start_mm = cylinder.start_mm + cylinder.radius_mm * (cosine * d + side * sine * e);
    line.end_mm = line.start_mm + cylinder.length_mm * cylinder.axis;
    line.length_mm = cylinder.length_mm;
  }
  return limbs;
}

std::vector<ModelLine> LimbLines(const MatcherModel& model, const Eigen::Vector3d& camera_in_part) {
  std::vector<ModelLine> limbs;
  for (const ModelCylinder& cylinder : model.cylinders) {
    if (const auto pair = CylinderLimbs(cylinder, camera_in_part)) {
      limbs.insert(limbs.end(), pair->begin(), pair->end());
    }
  }
  return limbs;
}

MatcherModel PrepareModel(const std::string& name,
                          int obj_id,
                          const cad::WireframeModel& wireframe,
                          const cad::TriangleMesh& mesh) {
  MatcherModel model;
  model.mesh = mesh;
  model.mesh_closed_outward = cad::IsClosedManifold(mesh) && EveryShellWoundOutward(mesh);
  model.name = name;
  model.obj_id = obj_id;
  model.wireframe = wireframe;
  const int vertex_count = static_cast<int>(wireframe.vertices_mm.size());
  model.vertex_degree.assign(wireframe.vertices_mm.size(), 0);
  for (size_t e = 0; e < wireframe.edges.size(); ++e) {
    const cad::WireframeEdge& edge = wireframe.edges[e];
    if (edge.start < 0 || edge.start >= vertex_count || edge.end < 0 || edge.end >= vertex_count) {
      throw std::invalid_argument("PrepareModel: model '" + name + "' edge " + std::to_string(e) +
                                  " refers to a missing vertex");
    }
    if (edge.seam) continue;
    ModelLine line;
    line.edge = static_cast<int>(e);
    line.start_vertex = edge.start;
    line.end_vertex = edge.end;
    line.start_mm = wireframe.vertices_mm[edge.start];
    line.end_mm = wireframe.vertices_mm[edge.end];
    line.length_mm = (line.end_mm - line.start_mm).norm();
    if (line.length_mm <= 0.0) continue;
    model.lines.push_back(line);
    ++model.vertex_degree[edge.start];
    ++model.vertex_degree[edge.end];
  }
  for (const cad::Circle3d& circle : wireframe.circles) {
    if (!(circle.radius_mm > 0.0)) {
      throw std::invalid_argument("PrepareModel: model '" + name + "' has a circle of radius <= 0");
    }
  }
  // Corners: every ordered pair of visible edges at a common vertex.
  for (size_t i = 0; i < model.lines.size(); ++i) {
    for (size_t j = 0; j < model.lines.size(); ++j) {
      if (i == j) continue;
      const ModelLine& a = model.lines[i];
      const ModelLine& b = model.lines[j];
      int vertex = -1;
      if (a.start_vertex == b.start_vertex || a.start_vertex == b.end_vertex)
        vertex = a.start_vertex;
      if (a.end_vertex == b.start_vertex || a.end_vertex == b.end_vertex) vertex = a.end_vertex;
      if (vertex < 0) continue;
      const Eigen::Vector3d& corner = wireframe.vertices_mm[vertex];
      const Eigen::Vector3d da =
          ((a.start_vertex == vertex ? a.end_mm : a.start_mm) - corner).normalized();
      const Eigen::Vector3d db =
          ((b.start_vertex == vertex ? b.end_mm : b.start_mm) - corner).normalized();
      model.corners.push_back({vertex, static_cast<int>(i), static_cast<int>(j), da.dot(db)});
    }
  }
  model.length_mm = cad::VisibleFeatureLength(wireframe);
  if (!(model.length_mm > 0.0)) {
    throw std::invalid_argument("PrepareModel: model '" + name + "' has no visible feature");
  }
  model.box_min_mm = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  model.box_max_mm = -model.box_min_mm;
  for (const ModelLine& line : model.lines) {
    for (const Eigen::Vector3d& p : {line.start_mm, line.end_mm}) {
      model.box_min_mm = model.box_min_mm.cwiseMin(p);
      model.box_max_mm = model.box_max_mm.cwiseMax(p);
    }
  }
  for (const cad::Circle3d& circle : wireframe.circles) {
    // Extent of a circle along axis i: radius · sqrt(1 − n_i²).
    const Eigen::Vector3d n = circle.normal.normalized();
    const Eigen::Vector3d extent =
        circle.radius_mm * (Eigen::Vector3d::Ones() - n.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
    model.box_min_mm = model.box_min_mm.cwiseMin(circle.centre_mm - extent);
    model.box_max_mm = model.box_max_mm.cwiseMax(circle.centre_mm + extent);
  }
  for (const ModelLine& line : model.lines) {
    const int count =
        std::max(1, static_cast<int>(std::ceil(line.length_mm / kFeatureSampleSpacingMm)));
    for (int k = 0; k < count; ++k) {
      const double t = (k + 0.5) / count;
      model.samples.push_back(
          {line.start_mm + t * (line.end_mm - line.start_mm), line.length_mm / count});
    }
  }
  for (const cad::Circle3d& circle : wireframe.circles) {
    const double circumference = 2.0 * std::numbers::pi * circle.radius_mm;
    const int count =
        std::max(8, static_cast<int>(std::ceil(circumference / kFeatureSampleSpacingMm)));
    const Eigen::Vector3d n = circle.normal.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d w = n.cross(u);
    for (int k = 0; k < count; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / count;
      model.samples.push_back(
          {circle.centre_mm + circle.radius_mm * (std::cos(angle) * u + std::sin(angle) * w),
           circumference / count});
    }
  }
  model.cylinders = FindCylinders(wireframe, mesh);
  return model;
}

double LowestHeight(const MatcherModel& model,
                    const Eigen::Vector3d& up_in_part,
                    const Eigen::Vector3d& point_in_part) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const ModelLine& line : model.lines) {
    lowest = std::min(lowest, up_in_part.dot(line.start_mm - point_in_part));
    lowest = std::min(lowest, up_in_part.dot(line.end_mm - point_in_part));
  }
  for (const cad::Circle3d& circle : model.wireframe.circles) {
    // The lowest point of a circle lies radius · sin(angle between normal and up) below its centre.
    const double cosine = std::abs(circle.normal.normalized().dot(up_in_part));
    const double sine = std::sqrt(std::max(0.0, 1.0 - cosine * cosine));
    lowest = std::min(lowest,
                      up_in_part.dot(circle.centre_mm - point_in_part) - circle.radius_mm * sine);
  }
  return lowest;
}

std::ostream& operator<<(std::ostream& os, const MatcherModel& model) {
  return os << "MatcherModel{'" << model.name << "' obj " << model.obj_id << ", "
            << model.lines.size() << " lines, " << model.wireframe.circles.size() << " circles, "
            << model.corners.size() << " corners, length " << model.length_mm << " mm}";
}

}  // namespace palletlab::recog
