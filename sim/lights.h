// The emitters of a scene as the path tracer samples and hits them (DESIGN §4.2): rectangles and
// tubes (the fluorescent tubes of thesis §4.2.1), small spheres (the calibration LED, §4.6) and a
// uniform ambient environment. Emitters are analytic shapes, not triangles in the Embree scene:
// BSDF-sampled rays are tested against them with exact ray–rectangle/cylinder/sphere tests
// (IntersectEmitters), and shadow rays are tested only against scene geometry, i.e. emitters do
// not shadow each other. Positions in mm, world frame; radiance linear RGB.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <optional>
#include <vector>

#include "scenes/scene.h"
#include "sim/embree_scene.h"
#include "sim/materials.h"

namespace palletlab::sim {

// A direction towards a light sampled from a shading point.
struct LightSample {
  Eigen::Vector3d wi = Eigen::Vector3d::UnitZ();  // unit, world frame, from the point to the light
  double distance_mm = 0.0;                       // to the sampled light point; ∞ for ambient
  Rgb radiance = Rgb::Zero();                     // emitted towards the shading point
  float pdf = 0.0f;                               // solid angle density, given this light
};

// A ray hitting an emitter.
struct EmitterHit {
  int light = -1;              // index in LightSet
  double t = 0.0;              // ray parameter
  Rgb radiance = Rgb::Zero();  // emitted back along the ray (zero on a rectangle's back)
};

class LightSet {
 public:
  // All ambient lights are merged into one environment of their summed radiance. The choice
  // probability of each light is proportional to an estimate of its irradiance at the world
  // origin (the pallet centre), floored at 10 % of uniform, so weak lights are still sampled.
  // Throws std::invalid_argument for a light with non-positive size.
  explicit LightSet(const std::vector<scenes::Light>& lights);

  int Size() const { return static_cast<int>(lights_.size()); }
  bool Empty() const { return lights_.empty(); }

  // Chooses a light from a uniform number; `pick_pdf` receives its probability.
  // Inline, as the other per-vertex accessors: they run at every path vertex.
  int Pick(float u, float& pick_pdf) const {
    int i = 0;
    while (i + 1 < Size() && u >= pick_cdf_[i]) ++i;
    pick_pdf = pick_probability_[i];
    return i;
  }
  float PickProbability(int light) const { return pick_probability_[light]; }
  // Where `u` lies within the interval of Pick's numbers that choose `light`, rescaled to
  // [0, 1): stratified pick numbers thus give stratified numbers for sampling the chosen light.
  float RemapPick(int light, float u) const {
    const float low = light > 0 ? pick_cdf_[light - 1] : 0.0f;
    const float high = pick_cdf_[light];
    return high > low ? std::clamp((u - low) / (high - low), 0.0f, 0x1.fffffep-1f) : 0.0f;
  }
  bool IsEnvironment(int light) const { return lights_[light].type == scenes::LightType::kAmbient; }

  // Samples light `light` as seen from `point_mm`; `normal` (unit, world) is the hemisphere that
  // the environment is sampled in (cosine-weighted). Nothing when the point cannot see the light.
  // u.x runs along a tube's axis (by the angle the axial position subtends at the point) and a
  // rectangle's `axis`.
  std::optional<LightSample> Sample(int light,
                                    const Eigen::Vector3d& point_mm,
                                    const Eigen::Vector3d& normal,
                                    const Eigen::Vector2f& u) const;

  // The density (solid angle) with which Sample(light, point_mm, normal, ·) returns direction
  // `wi` (unit), given that the ray from point_mm along wi hits the light at distance t_mm (∞ for
  // the environment).
  float Pdf(int light,
            const Eigen::Vector3d& point_mm,
            const Eigen::Vector3d& normal,
            const Eigen::Vector3d& wi,
            double t_mm) const;

  // The nearest emitter (not the environment) on the ray between ray.t_near and t_max.
  std::optional<EmitterHit> IntersectEmitters(const Ray& ray, double t_max) const;

  // Index of the environment light, or −1 when there is no ambient light.
  int Environment() const { return environment_; }
  // Radiance of the environment (zero without ambient light).
  Rgb EnvironmentRadiance() const {
    return environment_ >= 0 ? radiance_[environment_] : Rgb::Zero();
  }

 private:
  // Per-light constants of a tube, computed once per scene so that sampling (at every path
  // vertex) needs no per-ray division by the light's size.
  struct TubeConstants {
    Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();
    double radius2_mm2 = 0.0;
    double inv_two_radius = 0.0;  // 1 / (2 r), mm⁻¹
  };

  std::vector<scenes::Light> lights_;
  std::vector<TubeConstants> tubes_;  // per light; meaningful for tubes only
  std::vector<Rgb> radiance_;
  std::vector<float> pick_probability_;
  std::vector<float> pick_cdf_;
  // Per light: an axis-aligned box around the emitter, padded by 1 mm (empty for the
  // environment), that rays must cross before the exact test.
  // In float: the padding dwarfs float's rounding, and the slab test runs for every ray.
  std::vector<Eigen::Vector3f> bounds_low_;
  std::vector<Eigen::Vector3f> bounds_high_;
  // The box around all emitters' boxes (empty when there is none): most rays miss it.
  Eigen::Vector3f all_low_ = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f all_high_ = Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity());
  int environment_ = -1;
};

}  // namespace palletlab::sim
