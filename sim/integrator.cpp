#include "sim/integrator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace palletlab::sim {
namespace {

float PowerHeuristic(float pdf_a, float pdf_b) {
  const float a2 = pdf_a * pdf_a;
  const float b2 = pdf_b * pdf_b;
  return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

// A ray leaving `point_mm` along `direction` (unit), offset off the surface to the side the ray
// goes, so it does not hit the surface it starts on.
Ray SpawnRay(const Eigen::Vector3d& point_mm,
             const Eigen::Vector3d& normal_geometric,
             const Eigen::Vector3d& direction,
             double offset_mm) {
  Ray ray;
  const double side = normal_geometric.dot(direction) >= 0.0 ? 1.0 : -1.0;
  ray.origin_mm = point_mm + (side * offset_mm) * normal_geometric;
  ray.direction = direction;
  return ray;
}

// Walls of straight-through glass (PathTracerOptions::straight_through_glass) one ray crosses
// at most; beyond, the glass counts as opaque (bounds the loop).
constexpr int kMaxStraightThroughWalls = 8;

// Fresnel transmittance 1 − F of one wall of smooth glass crossed straight along `direction`.
// F is taken at the angle outside the glass on both walls: a ray refracted into a wall meets the
// far side at the refracted angle, whose reflectance equals that of the outside angle (Stokes),
// while the unrefracted straight ray would meet it at the outside angle and find total
// internal reflection beyond 42°.
float GlassWallTransmittance(const Bsdf& glass,
                             const RayHit& hit,
                             const Eigen::Vector3d& direction) {
  const double cos_outside = std::abs(hit.normal_world.dot(direction)) / direction.norm();
  return 1.0f - FresnelDielectric(static_cast<float>(cos_outside), glass.Ior());
}

// The precomputed tangent of `triangle` (ShadingObject::tangents_object) rotated into the world;
// nothing where there is none.
std::optional<Eigen::Vector3f> PrecomputedTangentWorld(const ShadingObject& object, int triangle) {
  if (!object.tangents_object || triangle < 0 ||
      triangle >= static_cast<int>(object.tangents_object->size())) {
    return std::nullopt;
  }
  const Eigen::Vector3f& tangent = (*object.tangents_object)[triangle];
  if (std::isnan(tangent.x())) return std::nullopt;
  return object.world_from_object * tangent;
}

}  // namespace

ShadingFrame ShadingFrameAt(const ShadingObject& object,
                            int triangle,
                            const Eigen::Vector3d& point,
                            const Eigen::Vector3f& normal) {
  if (object.grain_axis_world) {
    // The hint made unit length, so that MakeShadingFrame's test for a hint along the normal does
    // not depend on the part's size; on the axis itself it is zero and any tangent will do.
    const Eigen::Vector3f radial = (point - object.grain_axis_origin_world).cast<float>();
    Eigen::Vector3f along_circle = object.grain_axis_world->cross(radial);
    const float length = along_circle.norm();
    if (length > 0.0f) along_circle /= length;
    return MakeShadingFrame(normal, along_circle);
  }
  if (const std::optional<Eigen::Vector3f> tangent = PrecomputedTangentWorld(object, triangle)) {
    ShadingFrame frame;
    frame.n = normal;
    frame.s = *tangent;
    frame.t = normal.cross(frame.s);
    return frame;
  }
  return MakeShadingFrame(normal, object.tangent_world);
}

ShadingFrame SmoothShadingFrameAt(const ShadingObject& object,
                                  int triangle,
                                  const Eigen::Vector3d& point,
                                  const Eigen::Vector3f& normal) {
  // A turned grain's tangent follows the point and is made perpendicular to any normal already.
  if (object.grain_axis_world) return ShadingFrameAt(object, triangle, point, normal);
  return MakeShadingFrame(normal,
                          PrecomputedTangentWorld(object, triangle).value_or(object.tangent_world));
}

std::optional<Eigen::Vector3f> ShadingObject::SmoothNormalAt(int triangle, float u, float v) const {
  if (!normals_object || triangle < 0 || triangle >= static_cast<int>(normals_object->size()))
    return std::nullopt;
  const Eigen::Vector3f normal = InterpolatedNormal((*normals_object)[triangle], u, v);
  if (!normal.allFinite()) return std::nullopt;
  return world_from_object * normal;
}

std::vector<Eigen::Vector3f> ShadingTangentsOfMesh(const cad::TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> tangents(mesh.triangles.size(),
                                        Eigen::Vector3f::Constant(std::nanf("")));
  const int n = static_cast<int>(mesh.vertices_mm.size());
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    if ((t.array() < 0).any() || (t.array() >= n).any()) continue;
    const Eigen::Vector3d& a = mesh.vertices_mm[t[0]];
    const Eigen::Vector3d cross = (mesh.vertices_mm[t[1]] - a).cross(mesh.vertices_mm[t[2]] - a);
    // Eigen's normalized() returns a zero vector unchanged: test the degenerate case first.
    if (!(cross.norm() > 0.0) || !cross.allFinite()) continue;
    const Eigen::Vector3d normal = cross.normalized();
    if (const auto s = ShadingTangent(normal.cast<float>(), Eigen::Vector3f::UnitX()))
      tangents[i] = *s;
  }
  return tangents;
}

void PathTracerOptions::Check() const {
  if (max_depth < 0) throw std::invalid_argument("PathTracerOptions.max_depth must be >= 0");
  if (roulette_start_depth < 0)
    throw std::invalid_argument("PathTracerOptions.roulette_start_depth must be >= 0");
  if (!(ray_offset_mm > 0.0))
    throw std::invalid_argument("PathTracerOptions.ray_offset_mm must be > 0");
  if (!(regularise_roughness >= 0.0f && regularise_roughness <= 1.0f))
    throw std::invalid_argument("PathTracerOptions.regularise_roughness must lie in [0, 1]");
  if (!(indirect_clamp >= 0.0f) || std::isinf(indirect_clamp))
    throw std::invalid_argument("PathTracerOptions.indirect_clamp must be finite and >= 0");
}

PathTracer::PathTracer(const EmbreeScene& scene,
                       const std::vector<ShadingObject>& objects,
                       const LightSet& lights,
                       const PathTracerOptions& options)
    : scene_(scene), objects_(objects), lights_(lights), options_(options) {
  options.Check();
  for (size_t i = 0; i < objects_.size(); ++i) {
    any_straight_through_ = any_straight_through_ || StraightThrough(static_cast<int>(i));
  }
}

bool PathTracer::StraightThrough(int instance) const {
  const ShadingObject& object = objects_[instance];
  return options_.straight_through_glass && object.bsdf.IsDelta() && !object.pattern;
}

// Out of line, as TraceMirror below.
[[gnu::noinline]] float PathTracer::ShadowTransmittance(Ray shadow, PathStats& stats) const {
  ++stats.shadow_rays;
  float transmittance = 1.0f;
  // A few walls at most (a tube has four along a line); more is treated as opaque.
  for (int wall = 0; wall < kMaxStraightThroughWalls; ++wall) {
    if (wall > 0) ++stats.shadow_rays;
    const std::optional<RayHit> hit = scene_.IntersectUnrefined(shadow);
    if (!hit) return transmittance;
    if (!StraightThrough(hit->instance)) return 0.0f;
    transmittance *= GlassWallTransmittance(objects_[hit->instance].bsdf, *hit, shadow.direction);
    shadow.t_near = hit->t + options_.ray_offset_mm / shadow.direction.norm();
    if (!(shadow.t_near < shadow.t_far)) return transmittance;
  }
  return 0.0f;
}

// Out of line: glass is rare, and Radiance's loop, inlining the glass code, cost scenes without
// glass up to 8 % of their time (interleaved `palletlab bench render` runs, 2.00 → 2.16 CPU-s
// per pair); now 2.00 → 2.04–2.05.
[[gnu::noinline]] Rgb PathTracer::TraceMirror(const Eigen::Vector3d& point,
                                              const Eigen::Vector3d& normal_geometric,
                                              const ShadingFrame& frame,
                                              const Eigen::Vector3f& wo,
                                              float ior,
                                              Ray& mirror,
                                              std::optional<RayHit>& mirror_hit,
                                              PathStats& stats) const {
  const Eigen::Vector3f direction = frame.ToWorld(Eigen::Vector3f(-wo.x(), -wo.y(), wo.z()));
  const float reflectance = FresnelDielectric(wo.z(), ior);
  mirror = SpawnRay(point, normal_geometric, direction.cast<double>(), options_.ray_offset_mm);
  mirror_hit = scene_.IntersectUnrefined(mirror);
  ++stats.scene_rays;
  const double t_hit = mirror_hit ? mirror_hit->t : std::numeric_limits<double>::infinity();
  if (const std::optional<EmitterHit> emitter = lights_.IntersectEmitters(mirror, t_hit)) {
    return reflectance * emitter->radiance;
  }
  if (!mirror_hit && lights_.Environment() >= 0) return reflectance * lights_.EnvironmentRadiance();
  return Rgb::Zero();
}

Rgb PathTracer::Radiance(const Ray& camera_ray,
                         PixelSampler& sampler,
                         PathStats& stats,
                         const FirstVertexNumbers& first) const {
  return Radiance(camera_ray, scene_.Intersect(camera_ray), sampler, stats, first);
}

Rgb PathTracer::Radiance(const Ray& camera_ray,
                         const std::optional<RayHit>& first_hit,
                         PixelSampler& sampler,
                         PathStats& stats,
                         const FirstVertexNumbers& first) const {
  Rgb radiance = Rgb::Zero();
  Rgb throughput = Rgb::Ones();
  Ray ray = camera_ray;
  // The previous vertex, for the MIS weight of an emitter hit by a BSDF-sampled ray.
  bool previous_delta = true;  // the camera ray counts as a delta: emitters seen directly, weight 1
  float previous_pdf = 0.0f;
  Eigen::Vector3d previous_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_normal = Eigen::Vector3d::UnitZ();
  // Fireflies (scenes::RenderSettings::regularise_roughness): a diffuse floor vertex whose BSDF
  // sample hits glossy metal that reflects a tube is a caustic path that 16 samples find too
  // rarely, each with a huge weight. Production renderers regularise such paths: after the first
  // diffuse or rough vertex, later vertices are made at least as rough as
  // options_.regularise_roughness, so light sampling at the metal vertex finds the tube and MIS
  // spreads the caustic into a faint glow. Camera rays and first reflections are untouched.
  bool regularise = false;
  // Adds an indirect contribution (found after the first scattering vertex), clamped.
  const auto add_indirect = [&](Rgb contribution) {
    const float clamp = options_.indirect_clamp;
    const float largest = contribution.maxCoeff();
    if (clamp > 0.0f && largest > clamp) contribution *= clamp / largest;
    radiance += contribution;
  };

  // Straight-through glass (PathTracerOptions::straight_through_glass): once the path has
  // scattered at a non-delta vertex, whose light sample's shadow ray passes straight through
  // smooth glass, its BSDF-sampled continuation does too, so that both strategies of MIS see
  // the same light transport. Before that (what the camera sees through glass and in its
  // reflections), glass refracts and reflects.
  bool scattered = false;
  int walls_crossed = 0;
  float eta_scale = 1.0f;  // product of the squared index ratios of the refractions so far
  // Highlights in smooth glass (at the glass vertex below): the mirror ray of a glass vertex is
  // traced there; when the path then reflects, it is the path's next ray, whose emission is
  // already counted.
  Ray mirror_ray;
  std::optional<RayHit> mirror_hit;
  bool reuse_mirror_hit = false;
  for (int depth = 0;;) {
    const std::optional<RayHit> hit = depth == 0 && walls_crossed == 0 ? first_hit
                                      : reuse_mirror_hit               ? mirror_hit
                                                         : scene_.IntersectUnrefined(ray);
    if (!reuse_mirror_hit) ++stats.scene_rays;  // the camera ray's hit is counted here
    const bool emission_counted = reuse_mirror_hit;
    reuse_mirror_hit = false;
    const double t_hit = hit ? hit->t : std::numeric_limits<double>::infinity();

    // Emission reached by this ray: an emitter in front of the first surface, or the environment.
    const std::optional<EmitterHit> emitter = lights_.IntersectEmitters(ray, t_hit);
    if (emitter || !hit) {
      const int light = emitter ? emitter->light : lights_.Environment();
      if (light >= 0 && !emission_counted) {
        const Rgb le = emitter ? emitter->radiance : lights_.EnvironmentRadiance();
        float weight = 1.0f;
        if (!previous_delta) {
          const double t = emitter ? emitter->t : std::numeric_limits<double>::infinity();
          const float light_pdf =
              lights_.PickProbability(light) *
              lights_.Pdf(light, previous_point, previous_normal, ray.direction, t);
          weight = PowerHeuristic(previous_pdf, light_pdf);
        }
        if (depth >= 2) {
          add_indirect(throughput * le * weight);
        } else {
          radiance += throughput * le * weight;
        }
      }
      break;
    }
    if (depth >= options_.max_depth) break;
    if (any_straight_through_ && scattered && StraightThrough(hit->instance)) {
      // The ray keeps its origin and direction (the MIS density of an emitter it reaches
      // depends on the distance from the last vertex) and resumes past the wall.
      if (++walls_crossed > kMaxStraightThroughWalls) break;
      throughput *= GlassWallTransmittance(objects_[hit->instance].bsdf, *hit, ray.direction);
      ray.t_near = hit->t + options_.ray_offset_mm / ray.direction.norm();
      continue;
    }

    const ShadingObject& object = objects_[hit->instance];
    const Eigen::Vector3d point = ray.origin_mm + hit->t * ray.direction;
    const Bsdf& surface_bsdf = object.BsdfAt(point);
    const Bsdf bsdf = regularise ? surface_bsdf.WithMinimumRoughness(options_.regularise_roughness)
                                 : surface_bsdf;
    if (options_.regularise_roughness > 0.0f && bsdf.IsRougherThan(options_.regularise_roughness)) {
      regularise = true;
    }
    const Eigen::Vector3d& normal_geometric = hit->normal_world;
    // Opaque materials are two-sided: shade on the side of the viewer. Glass keeps the outward
    // normal, which tells inside from outside.
    Eigen::Vector3d normal = normal_geometric;
    if (!bsdf.IsTransmissive() && normal.dot(ray.direction) > 0.0) normal = -normal;
    // Smooth shading (ShadingObject::normals_object), for opaque materials: glass keeps its
    // facets, whose normals decide inside from outside. The smooth normal is turned to the
    // viewer's side of the facet, and not used where the viewer would see its back (a grazing
    // view just inside a smoothed silhouette).
    std::optional<Eigen::Vector3f> smooth;
    if (!bsdf.IsTransmissive()) smooth = object.SmoothNormalAt(hit->triangle, hit->u, hit->v);
    if (smooth) {
      if (smooth->cast<double>().dot(normal) < 0.0) *smooth = -*smooth;
      if (!(smooth->cast<double>().dot(ray.direction) < 0.0)) smooth.reset();
    }
    const ShadingFrame frame =
        smooth ? SmoothShadingFrameAt(object, hit->triangle, point, *smooth)
               : ShadingFrameAt(object, hit->triangle, point, normal.cast<float>());
    const Eigen::Vector3f wo = frame.ToLocal((-ray.direction).cast<float>());

    // Next-event estimation: one light, chosen by power, one sample on it. Its shadow ray is
    // traced after the BSDF sample below, which does not depend on it: the light sample's chain
    // of square roots and divisions then overlaps the BSDF sample's instead of stalling the
    // occlusion query (the numbers are drawn in the same order either way).
    bool shadow_pending = false;
    Ray shadow;
    Rgb shadow_f = Rgb::Zero();
    Eigen::Vector3f shadow_wi = Eigen::Vector3f::UnitZ();
    float shadow_cos_i = 0.0f;
    float shadow_light_pdf = 0.0f;
    Rgb shadow_radiance = Rgb::Zero();
    if (!bsdf.IsDelta() && !lights_.Empty()) {
      float pick_pdf = 0.0f;
      const float u_pick = sampler.Next1D();
      // The first vertex that samples a light takes the pixel's stratified numbers: under glass
      // that is the floor seen through the walls, several delta vertices deep, not the glass at
      // depth 0 (measured on a glass tube at 16 spp, `palletlab bench render --frame 217`: RMS
      // noise over the part 32.9 → 32.4 grey levels; the Fresnel choice between reflection and
      // refraction at each wall, not the light pick, makes most of it).
      const bool stratified = !scattered && first.light >= 0.0f && first.light < 1.0f;
      const int light = lights_.Pick(stratified ? first.light : u_pick, pick_pdf);
      Eigen::Vector2f u(sampler.Next1D(), sampler.Next1D());
      if (stratified) u.x() = lights_.RemapPick(light, first.light);
      if (const auto sample = lights_.Sample(light, point, normal, u);
          sample && (!smooth || sample->wi.dot(normal) > 0.0)) {
        // (With a smooth normal, a light behind the facet is not seen, whatever the normal says.)
        shadow_wi = frame.ToLocal(sample->wi.cast<float>());
        shadow_f = bsdf.Eval(wo, shadow_wi);
        shadow_cos_i = std::abs(shadow_wi.z());
        if ((shadow_f > 0.0f).any() && shadow_cos_i > 0.0f && (sample->radiance > 0.0f).any()) {
          shadow = SpawnRay(point, normal_geometric, sample->wi, options_.ray_offset_mm);
          if (std::isfinite(sample->distance_mm)) {
            shadow.t_far = std::max(0.0, sample->distance_mm - 2.0 * options_.ray_offset_mm);
          }
          shadow_light_pdf = pick_pdf * sample->pdf;
          shadow_radiance = sample->radiance;
          shadow_pending = true;
        }
      }
    }
    // The light sample's contribution, with the throughput of this vertex, unless blocked.
    const Rgb vertex_throughput = throughput;
    const auto trace_shadow = [&] {
      if (!shadow_pending) return;
      // Without straight-through glass in the scene, the one occlusion query inline.
      float transmittance = 1.0f;
      if (any_straight_through_) {
        transmittance = ShadowTransmittance(shadow, stats);
      } else {
        ++stats.shadow_rays;
        if (scene_.Occluded(shadow)) transmittance = 0.0f;
      }
      if (!(transmittance > 0.0f)) return;
      const float weight = PowerHeuristic(shadow_light_pdf, bsdf.Pdf(wo, shadow_wi));
      const Rgb contribution = vertex_throughput * shadow_f * shadow_radiance *
                               (transmittance * shadow_cos_i * weight / shadow_light_pdf);
      if (depth >= 1) {
        add_indirect(contribution);
      } else {
        radiance += contribution;
      }
    };

    // A smooth glass vertex reflects a light (or the environment) along its mirror direction
    // with probability F and refracts otherwise; sampled, a highlight of a fluorescent tube,
    // a hundred times the floor's radiance, lights 4 % of the samples: a streak of speckles
    // (on a glass tube at 16 spp, 89 % of the squared error against a 256-spp reference lay in
    // its highlights). So the mirror ray is traced here and its emission added with weight F,
    // whichever way the path goes on; a path that reflects continues along it without counting
    // that emission again (unbiased: the expectation of the sampled branch, taken exactly).
    const bool glass_vertex = bsdf.IsDelta();
    if (glass_vertex) {
      const Rgb reflected = TraceMirror(
          point, normal_geometric, frame, wo, bsdf.Ior(), mirror_ray, mirror_hit, stats);
      if (depth + 1 >= 2) {
        add_indirect(throughput * reflected);
      } else {
        radiance += throughput * reflected;
      }
    }

    // Continue the path by sampling the BSDF.
    const float u_lobe = sampler.Next1D();
    Eigen::Vector2f u(sampler.Next1D(), sampler.Next1D());
    if (!scattered && !bsdf.IsDelta() && (first.bsdf.array() >= 0.0f).all() &&
        (first.bsdf.array() < 1.0f).all()) {
      u = first.bsdf;
    }
    const std::optional<BsdfSample> sample = bsdf.Sample(wo, u_lobe, u);
    if (!sample) {
      trace_shadow();
      break;
    }
    throughput *= sample->f * (std::abs(sample->wi.z()) / sample->pdf);
    if (!(throughput > 0.0f).any() || !throughput.allFinite()) {
      trace_shadow();
      break;
    }
    // Unit to float rounding (the emitter tests take t as a distance) without normalising: the
    // BSDFs return unit local directions and the frame is orthonormal, so |wi| − 1 is a few
    // float ulps, and a square root and a division leave the vertex's dependency chain.
    const Eigen::Vector3d wi_world = frame.ToWorld(sample->wi).cast<double>();
    if (smooth && !(wi_world.dot(normal) > 0.0)) {
      // Above the smooth normal's hemisphere but into the facet: the path ends (absorbed).
      trace_shadow();
      break;
    }
    previous_delta = sample->is_delta;
    previous_pdf = sample->pdf;
    previous_point = point;
    previous_normal = normal;
    ray = SpawnRay(point, normal_geometric, wi_world, options_.ray_offset_mm);
    if (glass_vertex && sample->wi.z() * wo.z() > 0.0f) {
      ray = mirror_ray;
      reuse_mirror_hit = true;
    }
    trace_shadow();
    scattered = scattered || !bsdf.IsDelta();  // this vertex sampled a light
    walls_crossed = 0;

    // Refraction scales radiance by the squared index ratio, and the throughput with it; the
    // roulette must not read that as lost energy (pbrt's etaScale): inside a glass wall the
    // throughput is 1 / 1.5² of what it will be once out, and a roulette on it killed 56 % of
    // the paths through a glass tube's far walls and weighted the rest 2.25 × (on a glass tube at
    // 16 spp, `palletlab bench render --frame 217`: fireflies, crop pixels 32 grey levels above
    // the 256-spp reference, 433 → 4; RMS noise over the part 32.4 → 27.8 grey levels).
    if (bsdf.IsTransmissive() && wo.z() * sample->wi.z() < 0.0f) {
      const float ior2 = bsdf.Ior() * bsdf.Ior();
      eta_scale *= wo.z() > 0.0f ? ior2 : 1.0f / ior2;
    }
    // Russian roulette: continue with probability max(throughput), at least 5 %.
    if (depth + 1 >= options_.roulette_start_depth) {
      const float survive = std::clamp((throughput * eta_scale).maxCoeff(), 0.05f, 1.0f);
      if (sampler.Next1D() >= survive) break;
      throughput /= survive;
    }
    ++depth;
  }
  return radiance;
}

}  // namespace palletlab::sim
