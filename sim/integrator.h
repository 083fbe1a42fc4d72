// The path tracer (DESIGN §4.2): unidirectional paths from the camera with next-event estimation
// at every non-delta vertex and multiple importance sampling (power heuristic) between light and
// BSDF sampling, Russian roulette, and a maximum path length. Emitters are analytic (sim/lights.h):
// a BSDF-sampled ray is tested against them up to its first scene hit, and one that hits an
// emitter ends there (emitters are opaque and do not reflect); a ray that escapes sees the
// ambient environment. Smooth glass refracts and reflects what the camera sees; light reaches
// what lies under it straight through its walls (PathTracerOptions::straight_through_glass).
// All randomness comes from the caller's PixelSampler.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "cad/triangle_mesh.h"
#include "sim/embree_scene.h"
#include "sim/lights.h"
#include "sim/materials.h"
#include "sim/printed_sheet.h"
#include "sim/sampling.h"
#include "sim/shading_normals.h"

namespace palletlab::sim {

struct PathTracerOptions {
  // Largest number of scattering events on a path (pbrt's maxdepth): 0 shows emitters only, 1 is
  // direct lighting, 5 the scenes' default.
  int max_depth = 5;
  // Russian roulette from this many scattering events on.
  int roulette_start_depth = 3;
  // Offset of spawned rays from the surface along the geometric normal, mm: above Embree's float
  // intersection error at 1 m (about 1e-4 mm), far below any feature of a part.
  double ray_offset_mm = 1e-2;
  // Path regularisation against caustic fireflies (as scenes::RenderSettings, which documents
  // the rule): after a diffuse or rough vertex, later vertices' GGX α is raised to at least this;
  // 0 = off.
  float regularise_roughness = 0.5f;
  // Largest colour component of one indirect contribution (light reached after the first
  // scattering vertex), radiance; larger ones are scaled down to it. 0 = off.
  float indirect_clamp = 1.0f;
  // Light through smooth glass (as scenes::RenderSettings::straight_through_glass, which
  // documents the model): shadow rays, and paths after their first non-delta vertex, pass
  // straight through smooth glass, attenuated by its Fresnel transmittance. Off: glass is opaque
  // to shadow rays and refracts every path (exact, but what lies under glass is lit only by the
  // rare refracted paths that reach a light).
  bool straight_through_glass = true;

  // Throws std::invalid_argument naming the field: negative depths, a non-positive offset, a
  // regularisation roughness outside [0, 1] or a negative clamp.
  void Check() const;
};

// What the path tracer needs of one Embree instance.
struct ShadingObject {
  Bsdf bsdf;
  // The material's grain direction (the object's x axis), world frame; the local tangent u.
  Eigen::Vector3f tangent_world = Eigen::Vector3f::UnitX();
  // A printed sheet's disks (sim/printed_sheet.h): the ink's BSDF where the pattern says.
  std::shared_ptr<const PatternShading> pattern = nullptr;
  // Optional, precomputed once per mesh (ShadingTangentsOfMesh): per triangle of the instanced
  // mesh (RayHit::triangle), the shading tangent in the object frame, NaN where the grain is
  // (nearly) parallel to the triangle's normal; with the object's rotation `world_from_object`,
  // the path tracer then rotates the tangent instead of building it at every vertex.
  std::shared_ptr<const std::vector<Eigen::Vector3f>> tangents_object = nullptr;
  // Optional, per triangle of the instanced mesh: its corners' smooth shading normals in the
  // object frame (sim/shading_normals.h, scenes::RenderSettings::smooth_shading). Without them,
  // or where they are NaN, the facet's own normal shades.
  std::shared_ptr<const std::vector<CornerNormals>> normals_object = nullptr;
  Eigen::Matrix3f world_from_object = Eigen::Matrix3f::Identity();
  // A turned part's grain (scenes::Grain::kAroundZ): circles around this axis (unit, world),
  // through `grain_axis_origin_world`; the tangent then follows the hit point, and
  // `tangents_object` is not used.
  std::optional<Eigen::Vector3f> grain_axis_world = std::nullopt;
  Eigen::Vector3d grain_axis_origin_world = Eigen::Vector3d::Zero();

  // The smooth shading normal at barycentric (u, v) of `triangle` (RayHit), world frame, unit;
  // nothing without normals_object or where they are NaN.
  std::optional<Eigen::Vector3f> SmoothNormalAt(int triangle, float u, float v) const;

  const Bsdf& BsdfAt(const Eigen::Vector3d& point_world) const {
    return pattern && pattern->InkAtWorld(point_world) ? pattern->ink : bsdf;
  }
};

// The shading frame at a hit `point` (world, mm) of `object`'s triangle `triangle` (RayHit::
// triangle) with unit world normal `normal`. A turned grain runs along the circle through the point
// around the axis (per point, not per triangle: a flat end face's fan triangles are wide wedges,
// and a per-triangle tangent would facet the highlight). Otherwise the precomputed tangent
// rotated into the world where there is one (the tangent of MakeShadingFrame does not change when
// the normal flips), else MakeShadingFrame with `tangent_world`.
ShadingFrame ShadingFrameAt(const ShadingObject& object,
                            int triangle,
                            const Eigen::Vector3d& point,
                            const Eigen::Vector3f& normal);

// ShadingFrameAt for a shading normal that is not the facet's (smooth shading,
// ShadingObject::normals_object): the tangent hint (the precomputed one where there is one, else
// `tangent_world`) is made perpendicular to `normal` instead of taken as it is.
ShadingFrame SmoothShadingFrameAt(const ShadingObject& object,
                                  int triangle,
                                  const Eigen::Vector3d& point,
                                  const Eigen::Vector3f& normal);

// Per triangle of `mesh` (object frame, the grain along x): ShadingTangent(n, x) of the
// triangle's unit normal n, or NaN where there is none (or the triangle is degenerate).
std::vector<Eigen::Vector3f> ShadingTangentsOfMesh(const cad::TriangleMesh& mesh);

// Ray counts of one or more paths (integers, so sums are independent of thread order).
struct PathStats {
  std::int64_t scene_rays = 0;   // closest-hit queries
  std::int64_t shadow_rays = 0;  // occlusion queries (and shadow rays' queries through glass)
};

// Numbers in [0, 1) that replace the sampler's at a path's first non-delta vertex (the first
// surface that is not smooth glass: what the camera sees, directly or through glass), so that a
// pixel's samples can spread them over strata (the renderer passes per-pixel permutations of
// strata); a negative value means: draw from the sampler. The sampler's dimensions are consumed
// alike either way.
struct FirstVertexNumbers {
  // Picks the light of the light sample; remapped (LightSet::RemapPick), the first number of
  // the point on that light, so every light is sampled in proportion and evenly along u.x.
  float light = -1.0f;
  // The direction of the BSDF sample.
  Eigen::Vector2f bsdf = Eigen::Vector2f::Constant(-1.0f);
};

class PathTracer {
 public:
  // `objects` is indexed by EmbreeScene instance index; the scene must be committed. The
  // references must outlive the tracer.
  PathTracer(const EmbreeScene& scene,
             const std::vector<ShadingObject>& objects,
             const LightSet& lights,
             const PathTracerOptions& options);

  // Radiance arriving at the ray's origin along −ray.direction (ray.direction unit, world frame).
  // `first`: stratified numbers for the first non-delta vertex (see FirstVertexNumbers).
  Rgb Radiance(const Ray& ray,
               PixelSampler& sampler,
               PathStats& stats,
               const FirstVertexNumbers& first = {}) const;
  // The same for a ray whose closest hit `first_hit` the caller has traced already (camera rays
  // traced together, EmbreeScene::IntersectCoherent); counted in stats.scene_rays here.
  Rgb Radiance(const Ray& ray,
               const std::optional<RayHit>& first_hit,
               PixelSampler& sampler,
               PathStats& stats,
               const FirstVertexNumbers& first = {}) const;

 private:
  // The mirror ray of a smooth glass vertex (index of refraction `ior`) at `point`, seen along
  // `wo` (local to `frame`), and its closest hit, written to `mirror` and `mirror_hit`; returns
  // the emission the ray reaches there (an emitter's or the environment's; zero when it hits the
  // scene first) times the Fresnel reflectance.
  Rgb TraceMirror(const Eigen::Vector3d& point,
                  const Eigen::Vector3d& normal_geometric,
                  const ShadingFrame& frame,
                  const Eigen::Vector3f& wo,
                  float ior,
                  Ray& mirror,
                  std::optional<RayHit>& mirror_hit,
                  PathStats& stats) const;
  // Whether instance `instance` is smooth glass that light passes straight through.
  bool StraightThrough(int instance) const;
  // The fraction of light that reaches the end of `shadow` through straight-through glass: 0
  // when something else blocks it, else the product of the walls' Fresnel transmittances.
  float ShadowTransmittance(Ray shadow, PathStats& stats) const;

  const EmbreeScene& scene_;
  const std::vector<ShadingObject>& objects_;
  const LightSet& lights_;
  PathTracerOptions options_;
  bool any_straight_through_ = false;  // any instance is StraightThrough
};

}  // namespace palletlab::sim
