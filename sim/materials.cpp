#include "sim/materials.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace palletlab::sim {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
// Below this GGX α glass is treated as a perfectly smooth (delta) interface.
constexpr float kSmoothAlpha = 0.01f;

float Sqr(float x) { return x * x; }

Eigen::Vector3f Reflect(const Eigen::Vector3f& wo, const Eigen::Vector3f& n) {
  return -wo + 2.0f * wo.dot(n) * n;
}

// Refraction of wi through the interface with normal n (either side) and relative index eta
// (inside / outside, n pointing outside). Returns false on total internal reflection; etap is
// the index ratio actually used (eta or 1/eta).
bool Refract(
    const Eigen::Vector3f& wi, Eigen::Vector3f n, float eta, float& etap, Eigen::Vector3f& wt) {
  float cos_i = n.dot(wi);
  if (cos_i < 0.0f) {
    eta = 1.0f / eta;
    cos_i = -cos_i;
    n = -n;
  }
  const float sin2_t = std::max(0.0f, 1.0f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0f) return false;
  const float cos_t = std::sqrt(1.0f - sin2_t);
  wt = -wi / eta + (cos_i / eta - cos_t) * n;
  etap = eta;
  return true;
}

bool SameHemisphere(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return a.z() * b.z() > 0.0f;
}

}  // namespace

float FresnelConductor(float cos_theta_i, float eta, float kappa) {
  // Exact unpolarised Fresnel equations with a complex index (as pbrt-v4's FrComplex).
  using Complex = std::complex<float>;
  cos_theta_i = std::clamp(cos_theta_i, 0.0f, 1.0f);
  const Complex index(eta, kappa);
  const float sin2_i = 1.0f - cos_theta_i * cos_theta_i;
  const Complex sin2_t = sin2_i / (index * index);
  const Complex cos_t = std::sqrt(Complex(1.0f) - sin2_t);
  const Complex r_parallel = (index * cos_theta_i - cos_t) / (index * cos_theta_i + cos_t);
  const Complex r_perpendicular = (cos_theta_i - index * cos_t) / (cos_theta_i + index * cos_t);
  return 0.5f * (std::norm(r_parallel) + std::norm(r_perpendicular));
}

// The conductor Fresnel reflectance of FresnelConductor for three channels at once, in real
// arithmetic (the closed form of the complex equations, as pbrt-v3's FrConductor): the renderer
// evaluates it two or three times per metal vertex, and std::complex<float> division and sqrt
// (library calls that guard against overflow) cost more than the whole Embree query of the ray.
Rgb FresnelConductor(float cos_theta_i, const Rgb& eta, const Rgb& kappa) {
  const float c = std::clamp(cos_theta_i, 0.0f, 1.0f);
  const float cos2 = c * c;
  const float sin2 = 1.0f - cos2;
  const Rgb eta2 = eta.square();
  const Rgb kappa2 = kappa.square();
  const Rgb t0 = eta2 - kappa2 - sin2;
  const Rgb a2_plus_b2 = (t0.square() + 4.0f * eta2 * kappa2).sqrt();
  const Rgb t1 = a2_plus_b2 + cos2;
  const Rgb a = (0.5f * (a2_plus_b2 + t0)).max(0.0f).sqrt();
  const Rgb t2 = 2.0f * c * a;
  const Rgb rs = (t1 - t2) / (t1 + t2);
  const Rgb t3 = cos2 * a2_plus_b2 + sin2 * sin2;
  const Rgb t4 = t2 * sin2;
  const Rgb rp = rs * (t3 - t4) / (t3 + t4);
  return 0.5f * (rp + rs);
}

float FresnelDielectric(float cos_theta_i, float eta) {
  cos_theta_i = std::clamp(cos_theta_i, -1.0f, 1.0f);
  if (cos_theta_i < 0.0f) {
    eta = 1.0f / eta;
    cos_theta_i = -cos_theta_i;
  }
  const float sin2_t = (1.0f - cos_theta_i * cos_theta_i) / (eta * eta);
  if (sin2_t >= 1.0f) return 1.0f;
  const float cos_t = std::sqrt(1.0f - sin2_t);
  const float r_parallel = (eta * cos_theta_i - cos_t) / (eta * cos_theta_i + cos_t);
  const float r_perpendicular = (cos_theta_i - eta * cos_t) / (cos_theta_i + eta * cos_t);
  return 0.5f * (r_parallel * r_parallel + r_perpendicular * r_perpendicular);
}

Eigen::Vector3f SampleCosineHemisphere(const Eigen::Vector2f& u) {
  const float r = std::sqrt(u.x());
  const float phi = 2.0f * kPi * u.y();
  return {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0f, 1.0f - u.x()))};
}

float GgxDistribution::D(const Eigen::Vector3f& wm) const {
  if (wm.z() <= 0.0f) return 0.0f;
  const float d = Sqr(wm.x() / alpha_u) + Sqr(wm.y() / alpha_v) + Sqr(wm.z());
  return 1.0f / (kPi * alpha_u * alpha_v * d * d);
}

float GgxDistribution::Lambda(const Eigen::Vector3f& w) const {
  const float z2 = w.z() * w.z();
  if (z2 <= 0.0f) return 1e30f;
  const float a2_tan2 = (Sqr(alpha_u * w.x()) + Sqr(alpha_v * w.y())) / z2;
  return 0.5f * (std::sqrt(1.0f + a2_tan2) - 1.0f);
}

float GgxDistribution::VisibleD(const Eigen::Vector3f& w, const Eigen::Vector3f& wm) const {
  const float cos_w = std::abs(w.z());
  if (cos_w <= 0.0f) return 0.0f;
  return G1(w) * std::abs(w.dot(wm)) * D(wm) / cos_w;
}

Eigen::Vector3f GgxDistribution::SampleVisibleNormal(const Eigen::Vector3f& w,
                                                     const Eigen::Vector2f& u) const {
  // Heitz 2018, "Sampling the GGX distribution of visible normals": stretch to the hemisphere
  // configuration, sample the projected disc, unstretch.
  Eigen::Vector3f wh = Eigen::Vector3f(alpha_u * w.x(), alpha_v * w.y(), w.z()).normalized();
  if (wh.z() < 0.0f) wh = -wh;
  const float len2 = wh.x() * wh.x() + wh.y() * wh.y();
  const Eigen::Vector3f t1 =
      len2 > 1e-12f ? Eigen::Vector3f(Eigen::Vector3f(-wh.y(), wh.x(), 0.0f) / std::sqrt(len2))
                    : Eigen::Vector3f(Eigen::Vector3f::UnitX());
  const Eigen::Vector3f t2 = wh.cross(t1);
  const float r = std::sqrt(u.x());
  const float phi = 2.0f * kPi * u.y();
  const float p1 = r * std::cos(phi);
  const float s = 0.5f * (1.0f + wh.z());
  const float p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * r * std::sin(phi);
  const Eigen::Vector3f nh =
      p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2)) * wh;
  return Eigen::Vector3f(alpha_u * nh.x(), alpha_v * nh.y(), std::max(1e-6f, nh.z())).normalized();
}

Bsdf::Bsdf(const scenes::Material& material) {
  material.Check();
  model_ = material.model;
  albedo_ = material.albedo.cast<float>().array();
  eta_ = material.eta.cast<float>().array();
  kappa_ = material.kappa.cast<float>().array();
  const float alpha = static_cast<float>(material.roughness);
  const float a = static_cast<float>(material.anisotropy);
  // Machining marks run along the grain (local u): the surface is smoother along them and rougher
  // across them, so the highlight stretches across the marks, as on brushed or turned metal.
  alpha_u_ = std::max(1e-3f, alpha * (1.0f - a));
  alpha_v_ = std::min(1.0f, alpha / (1.0f - a));
  ior_ = static_cast<float>(material.ior);
  smooth_ = alpha < kSmoothAlpha;
}

Bsdf Bsdf::WithMinimumRoughness(float alpha) const {
  Bsdf b = *this;
  if (!(alpha > 0.0f) || model_ == scenes::MaterialModel::kDiffuse) return b;
  b.alpha_u_ = std::max(alpha_u_, alpha);
  b.alpha_v_ = std::max(alpha_v_, alpha);
  b.smooth_ = smooth_ && alpha < kSmoothAlpha;
  return b;
}

bool Bsdf::IsRougherThan(float alpha) const {
  if (model_ == scenes::MaterialModel::kDiffuse || model_ == scenes::MaterialModel::kPlastic)
    return true;
  return !smooth_ && std::min(alpha_u_, alpha_v_) >= alpha;
}

Rgb Bsdf::Eval(const Eigen::Vector3f& wo, const Eigen::Vector3f& wi) const {
  const GgxDistribution ggx{alpha_u_, alpha_v_};
  switch (model_) {
    case scenes::MaterialModel::kDiffuse:
      if (wo.z() <= 0.0f || wi.z() <= 0.0f) return Rgb::Zero();
      return albedo_ / kPi;
    case scenes::MaterialModel::kConductor: {
      if (wo.z() <= 0.0f || wi.z() <= 0.0f) return Rgb::Zero();
      const Eigen::Vector3f wm = (wo + wi).normalized();
      return FresnelConductor(wo.dot(wm), eta_, kappa_) *
             (ggx.D(wm) * ggx.G(wo, wi) / (4.0f * wo.z() * wi.z()));
    }
    case scenes::MaterialModel::kPlastic: {
      if (wo.z() <= 0.0f || wi.z() <= 0.0f) return Rgb::Zero();
      const Eigen::Vector3f wm = (wo + wi).normalized();
      const float coat = FresnelDielectric(wo.dot(wm), ior_) * ggx.D(wm) * ggx.G(wo, wi) /
                         (4.0f * wo.z() * wi.z());
      // Light entering and leaving the coat is attenuated by the coat's transmittance both ways,
      // which keeps the sum reciprocal and energy conserving.
      const float through =
          (1.0f - FresnelDielectric(wo.z(), ior_)) * (1.0f - FresnelDielectric(wi.z(), ior_));
      return albedo_ * (through / kPi) + coat;
    }
    case scenes::MaterialModel::kGlass: {
      if (smooth_) return Rgb::Zero();
      const float cos_o = wo.z();
      const float cos_i = wi.z();
      if (cos_o == 0.0f || cos_i == 0.0f) return Rgb::Zero();
      const bool reflect = cos_o * cos_i > 0.0f;
      const float etap = reflect ? 1.0f : (cos_o > 0.0f ? ior_ : 1.0f / ior_);
      Eigen::Vector3f wm = wi * etap + wo;
      if (wm.squaredNorm() < 1e-12f) return Rgb::Zero();
      wm.normalize();
      if (wm.z() < 0.0f) wm = -wm;
      if (wm.dot(wi) * cos_i < 0.0f || wm.dot(wo) * cos_o < 0.0f) return Rgb::Zero();
      const float fresnel = FresnelDielectric(wo.dot(wm), ior_);
      if (reflect) {
        return Rgb::Constant(ggx.D(wm) * ggx.G(wo, wi) * fresnel / std::abs(4.0f * cos_i * cos_o));
      }
      const float denom = Sqr(wi.dot(wm) + wo.dot(wm) / etap) * cos_i * cos_o;
      const float ft =
          ggx.D(wm) * (1.0f - fresnel) * ggx.G(wo, wi) * std::abs(wi.dot(wm) * wo.dot(wm) / denom);
      return Rgb::Constant(ft / (etap * etap));  // radiance is compressed entering the denser side
    }
  }
  return Rgb::Zero();
}

float Bsdf::Pdf(const Eigen::Vector3f& wo, const Eigen::Vector3f& wi) const {
  const GgxDistribution ggx{alpha_u_, alpha_v_};
  switch (model_) {
    case scenes::MaterialModel::kDiffuse:
      if (wo.z() <= 0.0f || wi.z() <= 0.0f) return 0.0f;
      return wi.z() / kPi;
    case scenes::MaterialModel::kConductor: {
      if (wo.z() <= 0.0f || wi.z() <= 0.0f) return 0.0f;
      const Eigen::Vector3f wm = (wo + wi).normalized();
      return ggx.VisibleD(wo, wm) / (4.0f * wo.dot(wm));
    }
    case scenes::MaterialModel::kPlastic: {
      if (wo.z() <= 0.0f || wi.z() <= 0.0f) return 0.0f;
      const Eigen::Vector3f wm = (wo + wi).normalized();
      const float fresnel_o = FresnelDielectric(wo.z(), ior_);
      const float p_coat =
          std::clamp(fresnel_o / (fresnel_o + (1.0f - fresnel_o) * albedo_.mean()), 0.05f, 0.95f);
      return p_coat * ggx.VisibleD(wo, wm) / (4.0f * wo.dot(wm)) + (1.0f - p_coat) * wi.z() / kPi;
    }
    case scenes::MaterialModel::kGlass: {
      if (smooth_) return 0.0f;
      const float cos_o = wo.z();
      const float cos_i = wi.z();
      if (cos_o == 0.0f || cos_i == 0.0f) return 0.0f;
      const bool reflect = cos_o * cos_i > 0.0f;
      const float etap = reflect ? 1.0f : (cos_o > 0.0f ? ior_ : 1.0f / ior_);
      Eigen::Vector3f wm = wi * etap + wo;
      if (wm.squaredNorm() < 1e-12f) return 0.0f;
      wm.normalize();
      if (wm.z() < 0.0f) wm = -wm;
      if (wm.dot(wi) * cos_i < 0.0f || wm.dot(wo) * cos_o < 0.0f) return 0.0f;
      const float r = FresnelDielectric(wo.dot(wm), ior_);
      if (reflect) return ggx.VisibleD(wo, wm) / (4.0f * std::abs(wo.dot(wm))) * r;
      const float denom = Sqr(wi.dot(wm) + wo.dot(wm) / etap);
      return ggx.VisibleD(wo, wm) * std::abs(wi.dot(wm)) / denom * (1.0f - r);
    }
  }
  return 0.0f;
}

std::optional<BsdfSample> Bsdf::Sample(const Eigen::Vector3f& wo,
                                       float u_lobe,
                                       const Eigen::Vector2f& u) const {
  const GgxDistribution ggx{alpha_u_, alpha_v_};
  BsdfSample sample;
  switch (model_) {
    case scenes::MaterialModel::kDiffuse:
      if (wo.z() <= 0.0f) return std::nullopt;
      sample.wi = SampleCosineHemisphere(u);
      break;
    case scenes::MaterialModel::kConductor: {
      if (wo.z() <= 0.0f) return std::nullopt;
      sample.wi = Reflect(wo, ggx.SampleVisibleNormal(wo, u));
      break;
    }
    case scenes::MaterialModel::kPlastic: {
      if (wo.z() <= 0.0f) return std::nullopt;
      const float fresnel_o = FresnelDielectric(wo.z(), ior_);
      const float p_coat =
          std::clamp(fresnel_o / (fresnel_o + (1.0f - fresnel_o) * albedo_.mean()), 0.05f, 0.95f);
      sample.wi =
          u_lobe < p_coat ? Reflect(wo, ggx.SampleVisibleNormal(wo, u)) : SampleCosineHemisphere(u);
      break;
    }
    case scenes::MaterialModel::kGlass: {
      const Eigen::Vector3f n = smooth_ ? Eigen::Vector3f::UnitZ() : ggx.SampleVisibleNormal(wo, u);
      const float r = FresnelDielectric(wo.dot(n), ior_);
      if (u_lobe < r) {
        sample.wi = Reflect(wo, n);
        if (!SameHemisphere(wo, sample.wi)) return std::nullopt;
      } else {
        float etap = 1.0f;
        if (!Refract(wo, n, ior_, etap, sample.wi)) return std::nullopt;
        if (SameHemisphere(wo, sample.wi) || sample.wi.z() == 0.0f) return std::nullopt;
        if (smooth_) {
          sample.is_delta = true;
          sample.pdf = 1.0f - r;
          sample.f = Rgb::Constant((1.0f - r) / (etap * etap) / std::abs(sample.wi.z()));
          return sample;
        }
      }
      if (smooth_) {
        sample.is_delta = true;
        sample.pdf = r;
        sample.f = Rgb::Constant(r / std::abs(sample.wi.z()));
        return sample;
      }
      break;
    }
  }
  sample.pdf = Pdf(wo, sample.wi);
  if (!(sample.pdf > 0.0f)) return std::nullopt;
  sample.f = Eval(wo, sample.wi);
  return sample;
}

}  // namespace palletlab::sim
