// The ray-tracing scene of the simulator: triangle meshes (one per part type) placed as
// instances, built into an Embree 3 BVH. The only file that includes Embree's headers is
// embree_scene.cpp; everything else sees this interface.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cad/triangle_mesh.h"

namespace palletlab::sim {

struct Ray {
  Eigen::Vector3d origin_mm = Eigen::Vector3d::Zero();     // world frame
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();    // world frame, need not be unit
  double t_near = 0.0;                                     // in units of |direction|
  double t_far = std::numeric_limits<double>::infinity();  // in units of |direction|
};

struct RayHit {
  double t = 0.0;     // hit point = origin + t · direction
  int instance = -1;  // index returned by EmbreeScene::AddInstance
  int triangle = -1;  // triangle index in the instanced mesh
  Eigen::Vector3d normal_world = Eigen::Vector3d::Zero();  // unit geometric normal, outward
  // Barycentric weights of the triangle's corners 1 and 2 at the hit (corner 0: 1 − u − v), as
  // Embree reports them (float precision; for interpolated shading normals).
  float u = 0.0f;
  float v = 0.0f;
};

struct EmbreeSceneStats {
  int meshes = 0;
  int instances = 0;
  int dropped_triangles = 0;  // degenerate triangles removed before Embree saw them
};

class EmbreeScene {
 public:
  EmbreeScene();
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Registers a mesh (part frame, mm) and returns its id. Triangles with non-finite vertices,
  // bad indices or zero area are dropped and counted, because Embree drops them silently.
  // Throws std::invalid_argument when no triangle is left.
  int AddMesh(const cad::TriangleMesh& mesh);

  // Places mesh `mesh_id` with `world_from_part`; returns the instance index hits report.
  int AddInstance(int mesh_id, const Eigen::Isometry3d& world_from_part);

  // Builds the BVH; call once after the last Add*, before any intersection.
  void Commit();

  // Closest hit along the ray, if any. A ray with a non-finite origin or direction, a zero
  // direction or a negative t_near throws std::invalid_argument (Embree would abort).
  std::optional<RayHit> Intersect(const Ray& ray) const;
  // As Intersect, but the hit's t is Embree's float ray parameter (relative error about 1e-7,
  // 1e-4 mm at 1 m) instead of its refinement in double: for path vertices, whose points need
  // only be far closer than the ray offset, and where the refinement's division lengthens every
  // vertex's chain of dependent operations. The normal is the same as Intersect's.
  std::optional<RayHit> IntersectUnrefined(const Ray& ray) const;

  // Closest hits of many rays at once, hits[i] for rays[i] (as Intersect would return them):
  // rtcIntersect1M flagged coherent, for rays that start together and diverge little (the camera
  // rays of one pixel), whose traversal then shares work. Throws as Intersect, and
  // std::invalid_argument when the spans differ in size.
  // `refine_t` false: t as IntersectUnrefined's.
  void IntersectCoherent(std::span<const Ray> rays,
                         std::span<std::optional<RayHit>> hits,
                         bool refine_t = true) const;

  // True when anything lies on the ray between t_near and t_far.
  bool Occluded(const Ray& ray) const;

  // Bare traversal, for the render benchmark's ceiling: rtcIntersect1 (or rtcOccluded1 when
  // `occlusion`) on every ray with nothing else (no checks, no double-precision hit refinement).
  // Returns how many rays hit. The rays must be valid (see Intersect).
  // `coherent_batch` > 0 (closest hits only): consecutive groups of that many rays (at most 64)
  // go through rtcIntersect1M flagged coherent, as IntersectCoherent traces them.
  std::int64_t CountHits(std::span<const Ray> rays, bool occlusion, int coherent_batch = 0) const;

  EmbreeSceneStats Stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "major.minor.patch" of the Embree library linked at run time.
std::string EmbreeVersion();

}  // namespace palletlab::sim
