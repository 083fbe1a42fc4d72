// Scattering functions (BSDFs) of the surface materials of scenes/material.h, as the path tracer
// evaluates and samples them (DESIGN §4.2; the thesis's parts are mostly machined metal, §3.2):
// Lambert; rough conductor (anisotropic GGX, complex Fresnel, visible-normal sampling after Heitz
// 2018); glossy plastic (Lambert base under a GGX dielectric coat); glass (smooth or rough
// dielectric with refraction). Directions are unit vectors in the local shading frame (z = normal,
// x = tangent u), pointing away from the surface; float, which is ample for shading.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "scenes/material.h"

namespace palletlab::sim {

using Rgb = Eigen::Array3f;  // linear RGB radiance, reflectance or BSDF value

// An orthonormal frame at a surface point: tangent s, bitangent t, normal n (world frame).
struct ShadingFrame {
  Eigen::Vector3f s = Eigen::Vector3f::UnitX();
  Eigen::Vector3f t = Eigen::Vector3f::UnitY();
  Eigen::Vector3f n = Eigen::Vector3f::UnitZ();

  Eigen::Vector3f ToLocal(const Eigen::Vector3f& v) const { return {s.dot(v), t.dot(v), n.dot(v)}; }
  Eigen::Vector3f ToWorld(const Eigen::Vector3f& v) const {
    return s * v.x() + t * v.y() + n * v.z();
  }
};

// The tangent of MakeShadingFrame: `tangent_hint` made perpendicular to `normal` (unit) and
// normalised; nothing when the hint is (nearly) parallel to the normal. Inline, as
// MakeShadingFrame: it runs at every path vertex, on the vertex's dependency chain.
inline std::optional<Eigen::Vector3f> ShadingTangent(const Eigen::Vector3f& normal,
                                                     const Eigen::Vector3f& tangent_hint) {
  const Eigen::Vector3f s = tangent_hint - tangent_hint.dot(normal) * normal;
  const float s2 = s.squaredNorm();
  if (s2 < 1e-6f) return std::nullopt;
  // As s.normalized(), with one division instead of three.
  return Eigen::Vector3f(s * (1.0f / std::sqrt(s2)));
}

// The frame with normal `normal` (unit) whose tangent is `tangent_hint` made perpendicular to it
// (the grain direction of anisotropic materials); any perpendicular tangent when the hint is
// (nearly) parallel to the normal.
inline ShadingFrame MakeShadingFrame(const Eigen::Vector3f& normal,
                                     const Eigen::Vector3f& tangent_hint) {
  ShadingFrame frame;
  frame.n = normal;
  if (const auto s = ShadingTangent(normal, tangent_hint)) {
    frame.s = *s;
  } else {
    // Any perpendicular (Duff et al. 2017 branchless basis would do; this is rare).
    Eigen::Vector3f p =
        std::abs(normal.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
    p -= p.dot(normal) * normal;
    frame.s = p * (1.0f / std::sqrt(p.squaredNorm()));
  }
  frame.t = normal.cross(frame.s);
  return frame;
}

struct BsdfSample {
  Eigen::Vector3f wi = Eigen::Vector3f::UnitZ();  // sampled direction, local frame
  Rgb f = Rgb::Zero();  // BSDF value (for a delta lobe: its weight divided by |cos θi|)
  float pdf = 0.0f;     // solid-angle density (for a delta lobe: the lobe's discrete probability)
  bool is_delta = false;
};

// Fresnel reflectance of a conductor with complex index η + iκ (relative to the outside) for the
// cosine of the incidence angle, unpolarised light.
float FresnelConductor(float cos_theta_i, float eta, float kappa);
// The same for three channels, in real arithmetic (the closed form of the complex equations):
// what the BSDF evaluates, several times per metal vertex.
Rgb FresnelConductor(float cos_theta_i, const Rgb& eta, const Rgb& kappa);
// Fresnel reflectance of a dielectric interface with relative index `eta` (inside / outside);
// a negative cosine means the light arrives from inside.
float FresnelDielectric(float cos_theta_i, float eta);

// The BSDF of one material. A value type without heap memory: the renderer builds one per object
// and evaluates it at every hit. Opaque materials (all but glass) reflect only into the
// hemisphere of wo and expect wo.z > 0 (the caller flips the frame to the side of the viewer).
class Bsdf {
 public:
  // Throws std::invalid_argument when material.Check() does.
  explicit Bsdf(const scenes::Material& material);

  // f(wo, wi), not including the cosine. Zero for delta lobes.
  Rgb Eval(const Eigen::Vector3f& wo, const Eigen::Vector3f& wi) const;
  // Solid-angle density with which Sample returns wi. Zero for delta lobes.
  float Pdf(const Eigen::Vector3f& wo, const Eigen::Vector3f& wi) const;
  // Samples wi from the uniforms u_lobe (which lobe) and u (direction); nothing when the sample
  // is absorbed or falls below the surface.
  std::optional<BsdfSample> Sample(const Eigen::Vector3f& wo,
                                   float u_lobe,
                                   const Eigen::Vector2f& u) const;

  // Path regularisation (sim/integrator.h): this BSDF with its GGX roughness raised to at least
  // `alpha` on both axes (smooth glass becomes rough glass when alpha exceeds the smooth limit).
  // Lambert is unchanged. alpha <= 0 returns the BSDF as it is.
  Bsdf WithMinimumRoughness(float alpha) const;
  // True for materials that scatter diffusely (Lambert, and plastic's Lambert base) or whose
  // GGX roughness is at least `alpha` on both axes: after such a vertex, the path tracer
  // regularises later glossy vertices.
  bool IsRougherThan(float alpha) const;

  // True when the BSDF is a pure delta distribution (smooth glass): no light sampling.
  bool IsDelta() const { return model_ == scenes::MaterialModel::kGlass && smooth_; }
  // True for glass, which lets light through and is therefore two-sided in a different way.
  bool IsTransmissive() const { return model_ == scenes::MaterialModel::kGlass; }
  scenes::MaterialModel Model() const { return model_; }
  float Ior() const { return ior_; }  // glass's index of refraction (meaningless for others)

 private:
  scenes::MaterialModel model_;
  Rgb albedo_;
  Rgb eta_;
  Rgb kappa_;
  float alpha_u_;
  float alpha_v_;
  float ior_;
  bool smooth_;
};

// GGX (Trowbridge–Reitz) microfacet distribution with anisotropic roughness α_u (along local x)
// and α_v (along y); exposed for the tests.
struct GgxDistribution {
  float alpha_u = 0.3f;
  float alpha_v = 0.3f;

  float D(const Eigen::Vector3f& wm) const;  // density of normals wm (wm.z > 0), per steradian
  float Lambda(const Eigen::Vector3f& w) const;
  float G1(const Eigen::Vector3f& w) const { return 1.0f / (1.0f + Lambda(w)); }
  // Height-correlated masking-shadowing.
  float G(const Eigen::Vector3f& wo, const Eigen::Vector3f& wi) const {
    return 1.0f / (1.0f + Lambda(wo) + Lambda(wi));
  }
  // Density of visible normals seen from w: G1(w) max(0, w·wm) D(wm) / |w.z|.
  float VisibleD(const Eigen::Vector3f& w, const Eigen::Vector3f& wm) const;
  // Samples a visible normal seen from w (Heitz 2018); w may lie in either hemisphere.
  Eigen::Vector3f SampleVisibleNormal(const Eigen::Vector3f& w, const Eigen::Vector2f& u) const;
};

// Cosine-weighted direction on the upper hemisphere (pdf cos θ / π) from two uniforms.
Eigen::Vector3f SampleCosineHemisphere(const Eigen::Vector2f& u);

}  // namespace palletlab::sim
