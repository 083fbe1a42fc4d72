#include "sim/materials.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sim/sampling.h"

namespace palletlab::sim {
namespace {

constexpr double kPi = std::numbers::pi;

struct NamedMaterial {
  std::string name;
  scenes::Material material;
};

std::vector<NamedMaterial> ReflectiveMaterials() {
  std::vector<NamedMaterial> materials;
  scenes::Material white;
  white.albedo = Eigen::Vector3d::Constant(1.0);
  materials.push_back({"white_diffuse", white});
  for (const char* name : {"steel", "aluminium", "brass", "plastic", "pallet"}) {
    materials.push_back({name, *scenes::MaterialPreset(name)});
  }
  scenes::Material rough = *scenes::MaterialPreset("aluminium");
  rough.roughness = 0.8;
  rough.anisotropy = 0.6;
  materials.push_back({"rough_anisotropic_aluminium", rough});
  scenes::Material white_plastic = *scenes::MaterialPreset("plastic");
  white_plastic.albedo = Eigen::Vector3d::Constant(1.0);
  white_plastic.roughness = 0.5;
  materials.push_back({"white_rough_plastic", white_plastic});
  return materials;
}

std::vector<Eigen::Vector3f> OutgoingDirections() {
  std::vector<Eigen::Vector3f> directions;
  for (const double theta_deg : {0.0, 30.0, 60.0, 80.0}) {
    const double theta = theta_deg * kPi / 180.0;
    directions.push_back(Eigen::Vector3f(
        std::sin(theta) * std::cos(0.7), std::sin(theta) * std::sin(0.7), std::cos(theta)));
  }
  return directions;
}

Eigen::Vector3f UniformSphere(float u1, float u2) {
  const float z = 1.0f - 2.0f * u1;
  const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  const float phi = 2.0f * static_cast<float>(kPi) * u2;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// ∫ f cos dω over the sphere by importance sampling the BSDF, and ∫ pdf dω and ∫ f cos dω by
// uniform sphere sampling.
struct Integrals {
  Eigen::Array3d importance = Eigen::Array3d::Zero();
  Eigen::Array3d uniform = Eigen::Array3d::Zero();
  double pdf_integral = 0.0;
  double max_pdf_mismatch = 0.0;  // |Sample().pdf − Pdf()| / Pdf()
};

Integrals Integrate(const Bsdf& bsdf, const Eigen::Vector3f& wo, int n) {
  Integrals result;
  for (int i = 0; i < n; ++i) {
    PixelSampler sampler(11, 0, i, 0);
    const float u_lobe = sampler.Next1D();
    const Eigen::Vector2f u(sampler.Next1D(), sampler.Next1D());
    if (const auto s = bsdf.Sample(wo, u_lobe, u)) {
      result.importance += (s->f * std::abs(s->wi.z()) / s->pdf).cast<double>();
      if (!s->is_delta) {
        const double pdf = bsdf.Pdf(wo, s->wi);
        result.max_pdf_mismatch =
            std::max(result.max_pdf_mismatch, std::abs(s->pdf - pdf) / std::max(pdf, 1e-30));
      }
    }
    const Eigen::Vector3f wi = UniformSphere(sampler.Next1D(), sampler.Next1D());
    result.uniform += (bsdf.Eval(wo, wi) * std::abs(wi.z())).cast<double>() * (4.0 * kPi);
    result.pdf_integral += bsdf.Pdf(wo, wi) * 4.0 * kPi;
  }
  result.importance /= n;
  result.uniform /= n;
  result.pdf_integral /= n;
  return result;
}

TEST(Bsdf, ReflectanceIsAtMostOneAndSamplingMatchesEvaluation) {
  constexpr int kSamples = 120000;
  for (const NamedMaterial& named : ReflectiveMaterials()) {
    const Bsdf bsdf(named.material);
    for (const Eigen::Vector3f& wo : OutgoingDirections()) {
      SCOPED_TRACE(named.name + " wo.z = " + std::to_string(wo.z()));
      const Integrals integrals = Integrate(bsdf, wo, kSamples);
      for (int c = 0; c < 3; ++c) {
        EXPECT_LE(integrals.importance[c], 1.005) << "channel " << c;
        // The two estimators of ∫ f cos dω agree within 2 % (plus 0.002 for dark channels).
        EXPECT_NEAR(
            integrals.importance[c], integrals.uniform[c], 0.02 * integrals.uniform[c] + 2e-3)
            << "channel " << c;
      }
      EXPECT_LE(integrals.pdf_integral, 1.02);
      EXPECT_LT(integrals.max_pdf_mismatch, 1e-3);
    }
  }
}

TEST(Bsdf, WhiteLambertReflectsEverything) {
  scenes::Material white;
  white.albedo = Eigen::Vector3d::Constant(1.0);
  const Integrals integrals = Integrate(Bsdf(white), Eigen::Vector3f(0.3f, 0.1f, 0.9487f), 10000);
  // Cosine sampling of a Lambertian: every sample weighs exactly the albedo.
  EXPECT_NEAR(integrals.importance[0], 1.0, 1e-5);
}

TEST(Bsdf, ReflectionIsReciprocal) {
  for (const NamedMaterial& named : ReflectiveMaterials()) {
    const Bsdf bsdf(named.material);
    for (int i = 0; i < 2000; ++i) {
      PixelSampler sampler(5, 0, i, 0);
      Eigen::Vector3f a = UniformSphere(sampler.Next1D(), sampler.Next1D());
      Eigen::Vector3f b = UniformSphere(sampler.Next1D(), sampler.Next1D());
      a.z() = std::abs(a.z()) + 1e-3f;
      b.z() = std::abs(b.z()) + 1e-3f;
      a.normalize();
      b.normalize();
      const Rgb ab = bsdf.Eval(a, b);
      const Rgb ba = bsdf.Eval(b, a);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(ab[c], ba[c], 1e-4f * std::max(1.0f, ab[c])) << named.name << " pair " << i;
      }
    }
  }
}

TEST(FresnelConductor, NormalIncidenceMatchesClosedForm) {
  for (const char* name : {"steel", "aluminium", "brass"}) {
    const scenes::Material m = *scenes::MaterialPreset(name);
    for (int c = 0; c < 3; ++c) {
      const double n = m.eta[c];
      const double k = m.kappa[c];
      const double expected = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
      EXPECT_NEAR(
          FresnelConductor(1.0f, static_cast<float>(n), static_cast<float>(k)), expected, 1e-5)
          << name << " channel " << c;
    }
  }
  // A conductor reflects everything at grazing incidence.
  EXPECT_NEAR(FresnelConductor(0.0f, 2.87f, 3.18f), 1.0f, 1e-5f);
}

TEST(FresnelConductor, RealClosedFormForThreeChannelsMatchesTheComplexEquations) {
  for (const char* name : {"steel", "aluminium", "brass"}) {
    const scenes::Material m = *scenes::MaterialPreset(name);
    const Rgb eta = m.eta.cast<float>().array();
    const Rgb kappa = m.kappa.cast<float>().array();
    for (int i = 0; i <= 50; ++i) {
      const float cos_theta = static_cast<float>(i) / 50.0f;
      const Rgb rgb = FresnelConductor(cos_theta, eta, kappa);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(rgb[c], FresnelConductor(cos_theta, eta[c], kappa[c]), 2e-5f)
            << name << " cos " << cos_theta << " channel " << c;
      }
    }
  }
}

TEST(Bsdf, MinimumRoughnessWidensGlossyLobesAndLeavesLambertAlone) {
  const Eigen::Vector3f wo = Eigen::Vector3f(0.3f, 0.1f, 1.0f).normalized();
  const Eigen::Vector3f mirror(-wo.x(), -wo.y(), wo.z());
  const Bsdf steel(*scenes::MaterialPreset("steel"));  // GGX α 0.175 × 0.357
  const Bsdf regularised = steel.WithMinimumRoughness(0.5f);
  // The peak in the mirror direction drops, a direction far off it gains.
  EXPECT_LT(regularised.Eval(wo, mirror)[1], 0.5f * steel.Eval(wo, mirror)[1]);
  const Eigen::Vector3f off = Eigen::Vector3f(0.6f, -0.5f, 0.6f).normalized();
  EXPECT_GT(regularised.Eval(wo, off)[1], steel.Eval(wo, off)[1]);
  // Below the material's own roughness, nothing changes.
  EXPECT_EQ(steel.WithMinimumRoughness(0.01f).Eval(wo, mirror)[1], steel.Eval(wo, mirror)[1]);
  EXPECT_EQ(steel.WithMinimumRoughness(0.0f).Eval(wo, off)[1], steel.Eval(wo, off)[1]);
  const Bsdf pallet(*scenes::MaterialPreset("pallet"));
  EXPECT_EQ(pallet.WithMinimumRoughness(0.9f).Eval(wo, off)[0], pallet.Eval(wo, off)[0]);
  // Smooth glass becomes rough glass, which light sampling can reach.
  const Bsdf glass(*scenes::MaterialPreset("glass"));
  EXPECT_TRUE(glass.IsDelta());
  EXPECT_FALSE(glass.WithMinimumRoughness(0.5f).IsDelta());
  // What counts as rough for the regularisation rule.
  EXPECT_TRUE(pallet.IsRougherThan(0.5f));
  EXPECT_TRUE(Bsdf(*scenes::MaterialPreset("plastic")).IsRougherThan(0.5f));
  EXPECT_FALSE(steel.IsRougherThan(0.5f));
  EXPECT_TRUE(regularised.IsRougherThan(0.5f));
  EXPECT_FALSE(glass.IsRougherThan(0.5f));
}

TEST(FresnelDielectric, MatchesSchlickEndpointsAndTotalInternalReflection) {
  EXPECT_NEAR(FresnelDielectric(1.0f, 1.5f), 0.04f, 1e-6f);
  EXPECT_NEAR(FresnelDielectric(-1.0f, 1.5f), 0.04f, 1e-6f);  // from inside, same at normal
  EXPECT_EQ(FresnelDielectric(-0.5f, 1.5f), 1.0f);            // beyond the critical angle
}

TEST(Bsdf, SmoothGlassSplitsLightIntoReflectionAndRefraction) {
  const Bsdf glass(*scenes::MaterialPreset("glass"));
  ASSERT_TRUE(glass.IsDelta());
  const Eigen::Vector3f wo = Eigen::Vector3f(0.5f, 0.0f, 0.8660254f);
  int reflected = 0;
  int refracted = 0;
  constexpr int kSamples = 20000;
  for (int i = 0; i < kSamples; ++i) {
    PixelSampler sampler(9, 0, i, 0);
    const auto s = glass.Sample(wo, sampler.Next1D(), {sampler.Next1D(), sampler.Next1D()});
    ASSERT_TRUE(s.has_value());
    ASSERT_TRUE(s->is_delta);
    if (s->wi.z() > 0) {
      ++reflected;
      EXPECT_NEAR(s->wi.x(), -wo.x(), 1e-6f);
    } else {
      ++refracted;
      // Snell: sin θt = sin θi / 1.5.
      EXPECT_NEAR(std::hypot(s->wi.x(), s->wi.y()), 0.5f / 1.5f, 1e-5f);
      // Radiance entering the glass is compressed by 1/η².
      EXPECT_NEAR(s->f[0] * std::abs(s->wi.z()) / s->pdf, 1.0f / 2.25f, 1e-5f);
    }
  }
  const double fresnel = FresnelDielectric(wo.z(), 1.5f);
  EXPECT_NEAR(static_cast<double>(reflected) / kSamples, fresnel, 0.005);
  EXPECT_EQ(reflected + refracted, kSamples);
}

TEST(Bsdf, RoughGlassSamplingMatchesEvaluation) {
  scenes::Material rough = *scenes::MaterialPreset("glass");
  rough.roughness = 0.3;
  const Bsdf glass(rough);
  ASSERT_FALSE(glass.IsDelta());
  for (const Eigen::Vector3f& wo : OutgoingDirections()) {
    SCOPED_TRACE("wo.z = " + std::to_string(wo.z()));
    const Integrals integrals = Integrate(glass, wo, 200000);
    // Entering the glass: reflected plus transmitted radiance × η² cannot exceed 1, so the
    // radiance-weighted total stays below 1 too.
    EXPECT_LE(integrals.importance[0], 1.005);
    EXPECT_NEAR(integrals.importance[0], integrals.uniform[0], 0.02 * integrals.uniform[0]);
    EXPECT_LE(integrals.pdf_integral, 1.02);
    EXPECT_LT(integrals.max_pdf_mismatch, 1e-3);
  }
}

TEST(GgxDistribution, ProjectedNormalsIntegrateToOne) {
  // ∫ D(m) cos θm dω = 1, also when anisotropic.
  const GgxDistribution ggx{0.4f, 0.1f};
  double sum = 0.0;
  constexpr int kSamples = 400000;
  for (int i = 0; i < kSamples; ++i) {
    PixelSampler sampler(2, 0, i, 0);
    const Eigen::Vector3f m = UniformSphere(sampler.Next1D(), sampler.Next1D());
    if (m.z() > 0) sum += ggx.D(m) * m.z() * 4.0 * kPi;
  }
  EXPECT_NEAR(sum / kSamples, 1.0, 0.02);
}

}  // namespace
}  // namespace palletlab::sim
