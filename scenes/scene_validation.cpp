#include "scenes/scene_validation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "cad/triangle_intersection.h"
#include "scenes/pinhole_camera.h"

namespace palletlab::scenes {
namespace {

using Box = Eigen::AlignedBox3d;

std::string Format(double value, int precision = 2) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  os << value;
  return os.str();
}

// Vertices of `mesh` and points spread over its triangles: for a triangle of area A,
// n = clamp(ceil(sqrt(2A) / spacing), 1, 16) and the centroids of the n² sub-triangles of its
// n-fold subdivision (so slivers get few points).
std::vector<Eigen::Vector3d> SurfaceSamples(const cad::TriangleMesh& mesh, double spacing_mm) {
  std::vector<Eigen::Vector3d> samples = mesh.vertices_mm;
  for (const Eigen::Vector3i& f : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_mm[static_cast<size_t>(f[0])];
    const Eigen::Vector3d& b = mesh.vertices_mm[static_cast<size_t>(f[1])];
    const Eigen::Vector3d& c = mesh.vertices_mm[static_cast<size_t>(f[2])];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const int n = std::clamp(static_cast<int>(std::ceil(std::sqrt(2 * area) / spacing_mm)), 1, 16);
    const Eigen::Vector3d u = (b - a) / n;
    const Eigen::Vector3d v = (c - a) / n;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; i + j < n; ++j) {
        // Upward sub-triangle (i, j), (i+1, j), (i, j+1) and, where it exists, the downward one.
        samples.push_back(a + (i + 1.0 / 3) * u + (j + 1.0 / 3) * v);
        if (i + j + 1 < n) samples.push_back(a + (i + 2.0 / 3) * u + (j + 2.0 / 3) * v);
      }
    }
  }
  return samples;
}

// A closed triangle mesh in the world frame with a bounding volume hierarchy over its triangles
// (median split on the longest axis, up to kLeafSize triangles per leaf). Hand-written: the only
// BVH among our dependencies is Embree's, which stays inside the renderer (DESIGN §6), and these
// queries (triangle pairs, point distance, ray parity) are short.
class Solid {
 public:
  Solid(std::string field, cad::TriangleMesh mesh)
      : field_(std::move(field)), mesh_(std::move(mesh)) {
    triangle_boxes_.reserve(mesh_.triangles.size());
    for (size_t t = 0; t < mesh_.triangles.size(); ++t) {
      Box box;
      for (int k = 0; k < 3; ++k)
        box.extend(mesh_.vertices_mm[static_cast<size_t>(mesh_.triangles[t][k])]);
      triangle_boxes_.push_back(box);
      box_.extend(box);
    }
    order_.resize(mesh_.triangles.size());
    std::iota(order_.begin(), order_.end(), 0);
    if (!order_.empty()) Build(0, static_cast<int>(order_.size()));
  }

  const std::string& Field() const { return field_; }
  const cad::TriangleMesh& Mesh() const { return mesh_; }
  const Box& Bounds() const { return box_; }
  double MinZ() const { return box_.min().z(); }

  // SurfaceSamples of the mesh, computed on the first call (the spacing is the same throughout
  // one FindSceneProblems call).
  const std::vector<Eigen::Vector3d>& Samples(double spacing_mm) const {
    if (!samples_) samples_ = SurfaceSamples(mesh_, spacing_mm);
    return *samples_;
  }

  cad::Triangle3d Triangle(int t) const {
    const Eigen::Vector3i& f = mesh_.triangles[static_cast<size_t>(t)];
    return {mesh_.vertices_mm[static_cast<size_t>(f[0])],
            mesh_.vertices_mm[static_cast<size_t>(f[1])],
            mesh_.vertices_mm[static_cast<size_t>(f[2])]};
  }

  // Calls visit(triangle index of this, triangle index of other) for every pair of triangles whose
  // boxes, grown by `margin`, overlap; stops when visit returns false.
  template <typename Visit>
  bool ForEachCandidatePair(const Solid& other, double margin, Visit&& visit) const {
    if (nodes_.empty() || other.nodes_.empty()) return true;
    std::vector<std::pair<int, int>> stack{{0, 0}};
    while (!stack.empty()) {
      const auto [a, b] = stack.back();
      stack.pop_back();
      const Node& na = nodes_[static_cast<size_t>(a)];
      const Node& nb = other.nodes_[static_cast<size_t>(b)];
      if (!Grown(na.box, margin).intersects(nb.box)) continue;
      const bool a_leaf = na.count > 0;
      const bool b_leaf = nb.count > 0;
      if (a_leaf && b_leaf) {
        for (int i = na.first; i < na.first + na.count; ++i) {
          const int ta = order_[static_cast<size_t>(i)];
          const Box grown = Grown(triangle_boxes_[static_cast<size_t>(ta)], margin);
          for (int j = nb.first; j < nb.first + nb.count; ++j) {
            const int tb = other.order_[static_cast<size_t>(j)];
            if (!grown.intersects(other.triangle_boxes_[static_cast<size_t>(tb)])) continue;
            if (!visit(ta, tb)) return false;
          }
        }
      } else if (b_leaf || (!a_leaf && na.box.volume() >= nb.box.volume())) {
        stack.emplace_back(na.first, b);
        stack.emplace_back(na.first + 1, b);
      } else {
        stack.emplace_back(a, nb.first);
        stack.emplace_back(a, nb.first + 1);
      }
    }
    return true;
  }

  // True when some triangle lies within `distance_mm` of `point`.
  bool IsNearSurface(const Eigen::Vector3d& point, double distance_mm) const {
    if (nodes_.empty()) return false;
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const Node& node = nodes_[static_cast<size_t>(stack.back())];
      stack.pop_back();
      if (node.box.exteriorDistance(point) > distance_mm) continue;
      if (node.count == 0) {
        stack.push_back(node.first);
        stack.push_back(node.first + 1);
        continue;
      }
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (cad::PointTriangleDistance(point, Triangle(order_[static_cast<size_t>(i)])) <=
            distance_mm) {
          return true;
        }
      }
    }
    return false;
  }

  // Point inside the closed mesh, by the parity of ray crossings, majority of three fixed
  // directions (a ray grazing an edge or a corner may count a crossing twice or not at all).
  bool Contains(const Eigen::Vector3d& point) const {
    if (!box_.contains(point)) return false;
    static const std::array<Eigen::Vector3d, 3> kDirections = {
        Eigen::Vector3d(0.5773, 0.5774, 0.5775).normalized(),
        Eigen::Vector3d(-0.3124, 0.8127, -0.4919).normalized(),
        Eigen::Vector3d(0.7071, -0.1234, -0.6963).normalized()};
    int inside_votes = 0;
    for (const Eigen::Vector3d& direction : kDirections) {
      if (CountCrossings(point, direction) % 2 == 1) ++inside_votes;
    }
    return inside_votes >= 2;
  }

 private:
  struct Node {
    Box box;
    int first = 0;  // leaf: first index into order_; inner: index of the left child (right = +1)
    int count = 0;  // leaf: triangle count; inner: 0
  };
  static constexpr int kLeafSize = 4;

  static Box Grown(const Box& box, double margin) {
    return Box(box.min().array() - margin, box.max().array() + margin);
  }

  int Build(int begin, int end) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Box box;
    Box centres;
    for (int i = begin; i < end; ++i) {
      const Box& tb = triangle_boxes_[static_cast<size_t>(order_[static_cast<size_t>(i)])];
      box.extend(tb);
      centres.extend(tb.center());
    }
    nodes_[static_cast<size_t>(index)].box = box;
    if (end - begin <= kLeafSize) {
      nodes_[static_cast<size_t>(index)].first = begin;
      nodes_[static_cast<size_t>(index)].count = end - begin;
      return index;
    }
    int axis = 0;
    centres.sizes().maxCoeff(&axis);
    const int middle = (begin + end) / 2;
    std::nth_element(
        order_.begin() + begin, order_.begin() + middle, order_.begin() + end, [&](int a, int b) {
          return triangle_boxes_[static_cast<size_t>(a)].center()[axis] <
                 triangle_boxes_[static_cast<size_t>(b)].center()[axis];
        });
    // Children are allocated consecutively: left at first, right at first + 1.
    const int left = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[static_cast<size_t>(index)].first = left;
    BuildInto(left, begin, middle);
    BuildInto(left + 1, middle, end);
    return index;
  }

  void BuildInto(int slot, int begin, int end) {
    // Build the subtree elsewhere and move its root into the reserved slot.
    const int built = Build(begin, end);
    nodes_[static_cast<size_t>(slot)] = nodes_[static_cast<size_t>(built)];
  }

  int CountCrossings(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
    int crossings = 0;
    std::vector<int> stack{0};
    const Eigen::Array3d inverse = direction.array().inverse();
    while (!stack.empty()) {
      const Node& node = nodes_[static_cast<size_t>(stack.back())];
      stack.pop_back();
      // Slab test of the ray against the node's box.
      const Eigen::Array3d t0 = (node.box.min().array() - origin.array()) * inverse;
      const Eigen::Array3d t1 = (node.box.max().array() - origin.array()) * inverse;
      const double t_near = t0.min(t1).maxCoeff();
      const double t_far = t0.max(t1).minCoeff();
      if (t_far < 0.0 || t_near > t_far) continue;
      if (node.count == 0) {
        stack.push_back(node.first);
        stack.push_back(node.first + 1);
        continue;
      }
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (cad::RayTriangleHit(origin, direction, Triangle(order_[static_cast<size_t>(i)]))) {
          ++crossings;
        }
      }
    }
    return crossings;
  }

  std::string field_;
  cad::TriangleMesh mesh_;
  Box box_;
  std::vector<Box> triangle_boxes_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
  mutable std::optional<std::vector<Eigen::Vector3d>> samples_;
};

struct PairContact {
  bool touching = false;      // some triangles meet within the tolerance
  bool intersecting = false;  // the solids interpenetrate beyond it
};

// A triangle pair crosses beyond the tolerance when each triangle reaches more than the
// tolerance to both sides of the other's plane and their common segment is longer than the
// tolerance. Resting contacts (coplanar faces, an edge or corner on a face, crossed edges
// touching at a point) fail one of these; a real interpenetration passes all three.
bool CrossesBeyond(const cad::TriangleIntersection& hit, double tolerance_mm) {
  return !hit.coplanar && hit.a_min_distance_mm < 0.0 && hit.a_max_distance_mm > 0.0 &&
         hit.b_min_distance_mm < 0.0 && hit.b_max_distance_mm > 0.0 &&
         hit.SegmentLengthMm() > tolerance_mm;
}

// Some sample point of `inner` inside `outer` and farther than the tolerance from its surface.
bool HasPointDeepInside(const std::vector<Eigen::Vector3d>& inner_samples,
                        const Solid& outer,
                        double tolerance_mm) {
  const Box region(outer.Bounds().min().array() + tolerance_mm,
                   outer.Bounds().max().array() - tolerance_mm);
  if (region.isEmpty()) return false;
  for (const Eigen::Vector3d& p : inner_samples) {
    if (!region.contains(p)) continue;
    if (outer.Contains(p) && !outer.IsNearSurface(p, tolerance_mm)) return true;
  }
  return false;
}

// Some point just inside `inner` (a triangle's centroid moved a few tolerances off its plane,
// kept when inside `inner` and away from its surface) that lies inside `outer` too, away from its
// surface. The surface samples of two solids in the same place lie on each other's surface and
// their triangles are coplanar, so neither test above sees them; these points do. Up to
// kMaxInsetTriangles triangles are tried (any one such point suffices).
bool HasInsetPointDeepInside(const Solid& inner, const Solid& outer, double tolerance_mm) {
  constexpr std::size_t kMaxInsetTriangles = 64;
  const std::size_t count = inner.Mesh().triangles.size();
  const std::size_t step = std::max<std::size_t>(1, count / kMaxInsetTriangles);
  const double inset_mm = 4.0 * tolerance_mm;
  for (std::size_t t = 0; t < count; t += step) {
    const cad::Triangle3d triangle = inner.Triangle(static_cast<int>(t));
    Eigen::Vector3d normal = (triangle[1] - triangle[0]).cross(triangle[2] - triangle[0]);
    if (normal.norm() < 1e-12) continue;
    normal.normalize();
    const Eigen::Vector3d centroid = (triangle[0] + triangle[1] + triangle[2]) / 3.0;
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector3d p = centroid + side * inset_mm * normal;
      if (inner.Contains(p) && !inner.IsNearSurface(p, tolerance_mm) && outer.Contains(p) &&
          !outer.IsNearSurface(p, tolerance_mm)) {
        return true;
      }
    }
  }
  return false;
}

PairContact Contact(const Solid& a, const Solid& b, double tolerance_mm, double spacing_mm) {
  // Samples are made once per solid, on first use.
  PairContact contact;
  const Box grown(a.Bounds().min().array() - tolerance_mm, a.Bounds().max().array() + tolerance_mm);
  if (!grown.intersects(b.Bounds())) return contact;
  a.ForEachCandidatePair(b, tolerance_mm, [&](int ta, int tb) {
    const std::optional<cad::TriangleIntersection> hit =
        cad::IntersectTriangles(a.Triangle(ta), b.Triangle(tb), tolerance_mm);
    if (!hit) return true;
    contact.touching = true;
    contact.intersecting = CrossesBeyond(*hit, tolerance_mm);
    return !contact.intersecting;
  });
  if (!contact.intersecting) {
    contact.intersecting = HasPointDeepInside(a.Samples(spacing_mm), b, tolerance_mm) ||
                           HasPointDeepInside(b.Samples(spacing_mm), a, tolerance_mm);
  }
  if (!contact.intersecting && contact.touching) {
    contact.intersecting = HasInsetPointDeepInside(a, b, tolerance_mm);
  }
  return contact;
}

Eigen::Vector3d CentreOfMassInWorld(const ResolvedPart& part) {
  try {
    return part.world_from_part * cad::CentreOfMass(part.part->mesh);
  } catch (const std::invalid_argument&) {
    // An imported mesh without positive volume: the centre of its bounding box instead.
    const cad::AxisAlignedBox box = cad::BoundingBox(part.part->mesh);
    return part.world_from_part * ((box.min_mm + box.max_mm) / 2);
  }
}

// The rectangle on the pallet top that each camera must see. Without parts: the square of side
// view_region_mm (clipped to the pallet) around the pallet centre, which a rig is normally aimed
// at. With parts: the parts' footprint (the box of their vertices in x and y), centred where they
// lie and at most that square's size, so a close-up rig framed for the parts passes while a rig
// that shows only a corner of them does not.
struct ViewRegion {
  Eigen::Vector2d centre_mm = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_mm = Eigen::Vector2d::Zero();
  const char* centre_name = "the pallet centre";  // what the centre is, in messages
  const char* name = "the pallet centre";         // what the region lies around
};

ViewRegion RegionToSee(const SceneValidationOptions& options,
                       const Pallet& pallet,
                       const std::vector<Solid>& parts) {
  ViewRegion region;
  region.half_mm = pallet.size_mm.cwiseMin(Eigen::Vector2d::Constant(options.view_region_mm)) / 2;
  Box footprint;
  for (const Solid& part : parts) footprint.extend(part.Bounds());
  if (footprint.isEmpty()) return region;  // no parts (or none with a triangle)
  region.centre_mm = footprint.center().head<2>();
  region.half_mm = region.half_mm.cwiseMin(footprint.sizes().head<2>() / 2);
  region.centre_name = "the parts' centre";
  region.name = "the parts";
  return region;
}

void CheckCamera(const SceneValidationOptions& options,
                 const ViewRegion& region,
                 const PinholeCamera& camera,
                 const std::string& field,
                 std::vector<SceneProblem>& problems) {
  const Eigen::Vector3d centre_mm(region.centre_mm.x(), region.centre_mm.y(), 0.0);
  const std::optional<Eigen::Vector2d> centre = Project(camera, centre_mm);
  const std::string centre_name = region.centre_name;
  if (!centre) {
    problems.push_back({field, centre_name + " is behind the camera"});
    return;
  }
  if (!IsInImage(camera, *centre)) {
    problems.push_back({field,
                        centre_name + " projects outside the image, at (" + Format(centre->x(), 1) +
                            ", " + Format(centre->y(), 1) + ") px"});
    return;
  }
  const Eigen::Vector2d& half = region.half_mm;
  const int n = options.view_grid_points;
  int visible = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector3d point(centre_mm.x() - half.x() + 2 * half.x() * i / (n - 1),
                                  centre_mm.y() - half.y() + 2 * half.y() * j / (n - 1),
                                  0.0);
      const std::optional<Eigen::Vector2d> pixel = Project(camera, point);
      if (pixel && IsInImage(camera, *pixel)) ++visible;
    }
  }
  const double fraction = static_cast<double>(visible) / (n * n);
  if (fraction < options.min_visible_pallet_fraction) {
    problems.push_back({field,
                        "sees only " + Format(100 * fraction, 0) + "% of the " +
                            Format(2 * half.x(), 0) + " x " + Format(2 * half.y(), 0) +
                            " mm region around " + region.name + " (at least " +
                            Format(100 * options.min_visible_pallet_fraction, 0) + "% required)"});
  }
}

std::vector<Eigen::Vector3d> LightSamplePoints(const Light& light) {
  std::vector<Eigen::Vector3d> points;
  switch (light.type) {
    case LightType::kPoint:
      points.push_back(light.position_mm);
      break;
    case LightType::kTube:
      for (int k = 0; k <= 8; ++k) {
        points.push_back(light.position_mm + light.axis * light.length_mm * (k / 8.0 - 0.5));
      }
      break;
    case LightType::kRectangle: {
      points.push_back(light.position_mm);
      const Eigen::Vector3d u = light.axis * light.size_mm.x() / 2;
      const Eigen::Vector3d v = light.normal.cross(light.axis) * light.size_mm.y() / 2;
      for (const double su : {-1.0, 1.0}) {
        for (const double sv : {-1.0, 1.0}) points.push_back(light.position_mm + su * u + sv * v);
      }
      break;
    }
    case LightType::kAmbient:
      break;
  }
  return points;
}

}  // namespace

void SceneValidationOptions::Check() const {
  if (!(contact_tolerance_mm > 0.0 && std::isfinite(contact_tolerance_mm))) {
    throw std::invalid_argument("SceneValidationOptions.contact_tolerance_mm must be positive");
  }
  if (!(view_region_mm > 0.0 && std::isfinite(view_region_mm))) {
    throw std::invalid_argument("SceneValidationOptions.view_region_mm must be positive");
  }
  if (!(surface_sample_spacing_mm > 0.0 && std::isfinite(surface_sample_spacing_mm))) {
    throw std::invalid_argument(
        "SceneValidationOptions.surface_sample_spacing_mm must be positive");
  }
  if (view_grid_points < 2 || view_grid_points > 1000) {
    throw std::invalid_argument("SceneValidationOptions.view_grid_points must lie in [2, 1000]");
  }
  if (!(min_visible_pallet_fraction > 0.0 && min_visible_pallet_fraction <= 1.0)) {
    throw std::invalid_argument(
        "SceneValidationOptions.min_visible_pallet_fraction must lie in (0, 1]");
  }
}

std::vector<SceneProblem> FindSceneProblems(const SceneValidationOptions& options,
                                            const Scene& scene,
                                            const ResolvedScene& resolved) {
  options.Check();
  if (resolved.parts.size() != scene.parts.size() ||
      resolved.clutter.size() != scene.clutter.size()) {
    throw std::invalid_argument("FindSceneProblems: the resolved scene is not of this scene");
  }
  const double tol = options.contact_tolerance_mm;
  const double spacing = options.surface_sample_spacing_mm;
  std::vector<SceneProblem> problems;

  std::vector<Solid> parts;
  parts.reserve(resolved.parts.size());
  for (const ResolvedPart& part : resolved.parts) {
    parts.emplace_back("parts[" + std::to_string(part.placement_index) + "]",
                       cad::Transformed(part.part->mesh, part.world_from_part));
  }
  std::vector<Solid> clutter;
  clutter.reserve(resolved.clutter.size());
  for (const ResolvedClutter& item : resolved.clutter) {
    clutter.emplace_back("clutter[" + std::to_string(item.clutter_index) + "]", item.mesh_in_world);
  }
  const Solid pallet("pallet", resolved.pallet_mesh_in_world);

  // Contacts between every pair of parts and between parts and clutter.
  const size_t np = parts.size();
  const size_t nc = clutter.size();
  std::vector<std::vector<PairContact>> part_part(np, std::vector<PairContact>(np));
  std::vector<std::vector<PairContact>> part_clutter(np, std::vector<PairContact>(nc));
  for (size_t i = 0; i < np; ++i) {
    for (size_t j = 0; j < i; ++j)
      part_part[i][j] = part_part[j][i] = Contact(parts[i], parts[j], tol, spacing);
    for (size_t k = 0; k < nc; ++k)
      part_clutter[i][k] = Contact(parts[i], clutter[k], tol, spacing);
  }

  const Eigen::Vector2d half_pallet = scene.pallet.size_mm / 2;
  for (size_t i = 0; i < np; ++i) {
    const Solid& solid = parts[i];
    const std::string& field = solid.Field();
    for (size_t j = 0; j < i; ++j) {
      if (part_part[i][j].intersecting)
        problems.push_back({field, "intersects " + parts[j].Field()});
    }
    for (size_t k = 0; k < nc; ++k) {
      if (part_clutter[i][k].intersecting) {
        problems.push_back({field, "intersects " + clutter[k].Field()});
      }
    }
    const double lowest = solid.MinZ();
    if (lowest < -tol) {
      problems.push_back({field, "sinks " + Format(-lowest, 3) + " mm into the pallet"});
    } else if (lowest > tol) {
      bool supported = false;
      for (size_t j = 0; j < np && !supported; ++j) {
        supported = j != i && part_part[i][j].touching && parts[j].MinZ() < lowest - tol;
      }
      for (size_t k = 0; k < nc && !supported; ++k) {
        supported = part_clutter[i][k].touching && clutter[k].MinZ() < lowest - tol;
      }
      if (!supported) {
        problems.push_back(
            {field,
             "floats " + Format(lowest, 3) + " mm above the pallet and rests on no other part"});
      }
    }
    double overhang = 0.0;
    for (const Eigen::Vector3d& v : solid.Mesh().vertices_mm) {
      overhang = std::max(overhang, (v.head<2>().cwiseAbs() - half_pallet).maxCoeff());
    }
    if (overhang > tol) {
      problems.push_back({field, "hangs " + Format(overhang, 3) + " mm off the pallet"});
    }
  }

  for (size_t k = 0; k < nc; ++k) {
    if (Contact(clutter[k], pallet, tol, spacing).intersecting) {
      problems.push_back({clutter[k].Field(), "intersects the pallet"});
    }
    for (size_t m = 0; m < k; ++m) {
      if (Contact(clutter[k], clutter[m], tol, spacing).intersecting) {
        problems.push_back({clutter[k].Field(), "intersects " + clutter[m].Field()});
      }
    }
  }

  const ViewRegion region = RegionToSee(options, scene.pallet, parts);
  CheckCamera(options, region, scene.rig.left, "rig.left", problems);
  CheckCamera(options, region, scene.rig.right, "rig.right", problems);
  if (options.require_parts_in_view) {
    for (size_t i = 0; i < np; ++i) {
      const Eigen::Vector3d com = CentreOfMassInWorld(resolved.parts[i]);
      for (const auto& [camera, name] :
           {std::pair<const PinholeCamera*, const char*>{&scene.rig.left, "left"},
            {&scene.rig.right, "right"}}) {
        const std::optional<Eigen::Vector2d> pixel = Project(*camera, com);
        if (!pixel || !IsInImage(*camera, *pixel)) {
          problems.push_back(
              {parts[i].Field(), std::string("is outside the ") + name + " camera's view"});
        }
      }
    }
  }

  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const std::string field = "lights[" + std::to_string(l) + "]";
    std::vector<std::string> inside;
    for (const Eigen::Vector3d& p : LightSamplePoints(scene.lights[l])) {
      auto note = [&](const std::string& what) {
        if (std::find(inside.begin(), inside.end(), what) == inside.end()) inside.push_back(what);
      };
      if ((p.head<2>().cwiseAbs() - half_pallet).maxCoeff() < 0.0 && p.z() < 0.0 &&
          p.z() > -scene.pallet.thickness_mm) {
        note("the pallet");
      }
      for (const Solid& s : parts) {
        if (s.Contains(p)) note(s.Field());
      }
      for (const Solid& s : clutter) {
        if (s.Contains(p)) note(s.Field());
      }
    }
    for (const std::string& what : inside) problems.push_back({field, "lies inside " + what});
  }
  return problems;
}

void ValidateScenes(const SceneValidationOptions& options,
                    const std::vector<NamedScene>& scenes,
                    const std::string& consequence) {
  constexpr int kMaxListed = 20;
  std::string listed;
  int problems = 0, scenes_with_problems = 0;
  for (const NamedScene& named : scenes) {
    const std::vector<SceneProblem> found =
        FindSceneProblems(options, *named.scene, *named.resolved);
    if (!found.empty()) ++scenes_with_problems;
    for (const SceneProblem& problem : found) {
      if (++problems <= kMaxListed)
        listed += "\n  " + named.name + ": " + problem.field + ": " + problem.message;
    }
  }
  if (problems == 0) return;
  if (problems > kMaxListed)
    listed += "\n  ... and " + std::to_string(problems - kMaxListed) + " more";
  throw std::runtime_error(
      std::to_string(problems) + (problems == 1 ? " problem" : " problems") + " in " +
      std::to_string(scenes_with_problems) + (scenes_with_problems == 1 ? " scene" : " scenes") +
      " that could not be physically real (parts intersecting, floating or off the pallet, "
      "lights inside solids, cameras that miss the pallet); " +
      consequence + ":" + listed);
}

bool operator==(const SceneProblem& a, const SceneProblem& b) {
  return a.field == b.field && a.message == b.message;
}

std::ostream& operator<<(std::ostream& os, const SceneProblem& problem) {
  return os << problem.field << ": " << problem.message;
}

std::ostream& operator<<(std::ostream& os, const SceneValidationOptions& options) {
  return os << "SceneValidationOptions{contact_tolerance_mm " << options.contact_tolerance_mm
            << ", surface_sample_spacing_mm " << options.surface_sample_spacing_mm
            << ", view_region_mm " << options.view_region_mm << ", view_grid_points "
            << options.view_grid_points << ", min_visible_pallet_fraction "
            << options.min_visible_pallet_fraction << ", require_parts_in_view "
            << options.require_parts_in_view << "}";
}

}  // namespace palletlab::scenes
