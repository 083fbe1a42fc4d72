// Issue 5 (near-mirror metal): checks of the anisotropic GGX conductor's sampling that do not
// trust its own visible-normal sampler. Reference integrals draw microfacet normals from D(m) cos
// θm in closed form (stretched-slope inversion, independent of Heitz's VNDF code), so narrow lobes
// (α 0.01 × 0.04, where uniform-sphere estimates of materials_test.cpp are hopeless) are checked
// too: the sampling pdf integrates to one, the histogram of sampled directions matches Pdf(), and a
// conductor with Fresnel ≈ 1 reflects all but the single-scattering loss (a white furnace).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "sim/materials.h"
#include "sim/sampling.h"

namespace palletlab::sim {
namespace {

// A microfacet normal with density D(m) cos θm: the standard GGX slope distribution
// P22(x, y) = 1 / (π (1 + x² + y²)²) sampled by inversion (radius² = u / (1 − u)) and stretched by
// (α_u, α_v).
Eigen::Vector3d SampleProjectedNormal(const GgxDistribution& ggx, double u1, double u2) {
  const double r = std::sqrt(u1 / (1.0 - u1));
  const double phi = 2.0 * std::numbers::pi * u2;
  const double slope_x = ggx.alpha_u * r * std::cos(phi);
  const double slope_y = ggx.alpha_v * r * std::sin(phi);
  return Eigen::Vector3d(-slope_x, -slope_y, 1.0).normalized();
}

Eigen::Vector3d Reflect(const Eigen::Vector3d& wo, const Eigen::Vector3d& m) {
  return -wo + 2.0 * wo.dot(m) * m;
}

scenes::Material Conductor(double roughness, double anisotropy, double kappa) {
  scenes::Material m = *scenes::MaterialPreset("aluminium");
  m.roughness = roughness;
  m.anisotropy = anisotropy;
  if (kappa > 0.0) {
    m.eta = Eigen::Vector3d::Constant(1.0);
    m.kappa = Eigen::Vector3d::Constant(kappa);
  }
  return m;
}

// The α of Bsdf (scenes/material.h): α (1 − a) along the grain, α / (1 − a) across it.
GgxDistribution Alphas(double roughness, double anisotropy) {
  return {static_cast<float>(std::max(1e-3, roughness * (1.0 - anisotropy))),
          static_cast<float>(std::min(1.0, roughness / (1.0 - anisotropy)))};
}

struct Case {
  double roughness;
  double anisotropy;
  Eigen::Vector3f wo;
  std::string name;
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  const std::array<std::array<double, 2>, 4> materials = {
      {{0.02, 0.5}, {0.02, 0.0}, {0.2, 0.5}, {0.3, 0.8}}};
  for (const auto& [roughness, anisotropy] : materials) {
    for (const double theta_deg : {0.0, 35.0, 70.0}) {
      for (const double phi_deg : {0.0, 50.0, 90.0}) {
        const double theta = theta_deg * std::numbers::pi / 180.0;
        const double phi = phi_deg * std::numbers::pi / 180.0;
        cases.push_back({roughness,
                         anisotropy,
                         Eigen::Vector3f(static_cast<float>(std::sin(theta) * std::cos(phi)),
                                         static_cast<float>(std::sin(theta) * std::sin(phi)),
                                         static_cast<float>(std::cos(theta))),
                         "alpha " + std::to_string(roughness) + " aniso " +
                             std::to_string(anisotropy) + " theta " + std::to_string(theta_deg) +
                             " phi " + std::to_string(phi_deg)});
      }
    }
  }
  return cases;
}

// Histogram bin of a reflected direction: the stretched slopes of its half vector, on an 8 × 8 grid
// over [−2, 2]², and one bin for everything else.
constexpr int kGrid = 8;
int Bin(const GgxDistribution& ggx, const Eigen::Vector3d& wo, const Eigen::Vector3d& wi) {
  const Eigen::Vector3d m = (wo + wi).normalized();
  const double x = -m.x() / (m.z() * ggx.alpha_u);
  const double y = -m.y() / (m.z() * ggx.alpha_v);
  const int i = static_cast<int>(std::floor((x + 2.0) / 4.0 * kGrid));
  const int j = static_cast<int>(std::floor((y + 2.0) / 4.0 * kGrid));
  if (i < 0 || j < 0 || i >= kGrid || j >= kGrid) return kGrid * kGrid;
  return j * kGrid + i;
}

// The conductor's own importance sample from the next numbers of `sampler` (lobe, then direction).
std::optional<BsdfSample> SampleBsdf(const Bsdf& bsdf,
                                     const Eigen::Vector3f& wo,
                                     PixelSampler& sampler) {
  const float u_lobe = sampler.Next1D();
  const Eigen::Vector2f u(sampler.Next1D(), sampler.Next1D());
  return bsdf.Sample(wo, u_lobe, u);
}

// The reference estimator's weight dωi / pdf(m) for the mirror direction of a microfacet normal m
// drawn from D(m) cos θm: the Jacobian 4 |wo·m| of reflection over the density of m. It uses none
// of the BSDF's own sampling code.
double ReflectionWeight(const GgxDistribution& ggx,
                        const Eigen::Vector3d& wo,
                        const Eigen::Vector3d& m) {
  return 4.0 * std::abs(wo.dot(m)) / (ggx.D(m.cast<float>()) * m.z());
}

TEST(AnisotropicGgxConductor, SamplingPdfIntegratesToOneAndMatchesTheHistogram) {
  constexpr int kSamples = 100000;
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    const Bsdf bsdf(Conductor(c.roughness, c.anisotropy, 0.0));
    const GgxDistribution ggx = Alphas(c.roughness, c.anisotropy);
    const Eigen::Vector3d wo = c.wo.cast<double>().normalized();
    std::vector<double> sampled(kGrid * kGrid + 1, 0.0);
    std::vector<double> expected(kGrid * kGrid + 1, 0.0);
    double rejected = 0.0;
    double pdf_integral = 0.0;
    double max_pdf_mismatch = 0.0;
    for (int i = 0; i < kSamples; ++i) {
      PixelSampler sampler(21, 0, i, 0);
      if (const auto s = SampleBsdf(bsdf, c.wo, sampler)) {
        sampled[Bin(ggx, wo, s->wi.cast<double>())] += 1.0 / kSamples;
        const float pdf = bsdf.Pdf(c.wo, s->wi);
        ASSERT_GT(pdf, 0.0f) << "a sampled direction the pdf says cannot be sampled";
        max_pdf_mismatch = std::max(max_pdf_mismatch, std::abs(s->pdf - pdf) / double{pdf});
      } else {
        rejected += 1.0 / kSamples;
      }
      // ∫ Pdf(wi) dωi = ∫ Pdf(wi(m)) 4 |wo·m| dωm, estimated with m drawn from D(m) cos θm.
      const Eigen::Vector3d m =
          SampleProjectedNormal(ggx, sampler.NextDouble(), sampler.NextDouble());
      const Eigen::Vector3d wi = Reflect(wo, m);
      const double weight =
          bsdf.Pdf(c.wo, wi.cast<float>()) * ReflectionWeight(ggx, wo, m) / kSamples;
      if (!(weight > 0.0)) continue;
      pdf_integral += weight;
      expected[Bin(ggx, wo, wi)] += weight;
    }
    // Directions below the horizon are rejected by Sample and have no density in Pdf.
    EXPECT_NEAR(pdf_integral + rejected, 1.0, 0.01);
    EXPECT_LT(max_pdf_mismatch, 1e-3);
    for (size_t b = 0; b < sampled.size(); ++b) {
      // Binomial noise of 1e5 samples: σ ≤ 0.0016 per bin; both estimates are noisy.
      EXPECT_NEAR(sampled[b], expected[b], 0.006 + 0.05 * expected[b]) << "bin " << b;
    }
  }
}

TEST(AnisotropicGgxConductor, WhiteFurnaceLosesOnlyTheSingleScatteringShare) {
  constexpr int kSamples = 100000;
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    // η = 1, κ = 1000: Fresnel reflectance 1 − 4e−6 at every angle.
    const Bsdf bsdf(Conductor(c.roughness, c.anisotropy, 1000.0));
    const GgxDistribution ggx = Alphas(c.roughness, c.anisotropy);
    const Eigen::Vector3d wo = c.wo.cast<double>().normalized();
    double importance = 0.0;
    double reference = 0.0;
    float min_weight = 1e30f;
    int accepted = 0;
    for (int i = 0; i < kSamples; ++i) {
      PixelSampler sampler(23, 0, i, 0);
      if (const auto s = SampleBsdf(bsdf, c.wo, sampler)) {
        const float w = s->f[1] * s->wi.z() / s->pdf;
        importance += w / kSamples;
        min_weight = std::min(min_weight, w);
        ++accepted;
      }
      const Eigen::Vector3d m =
          SampleProjectedNormal(ggx, sampler.NextDouble(), sampler.NextDouble());
      const Eigen::Vector3d wi = Reflect(wo, m);
      if (wi.z() <= 0.0) continue;
      reference +=
          bsdf.Eval(c.wo, wi.cast<float>())[1] * wi.z() * ReflectionWeight(ggx, wo, m) / kSamples;
    }
    // Sampled weights are G(wo, wi) / G1(wo) ≤ 1 times F: never black inside the lobe.
    EXPECT_LE(importance, 1.0 + 1e-4);
    EXPECT_NEAR(importance, reference, 0.01);
    // A smooth conductor loses little to masking: ≥ 97 % at α ≤ 0.04 and 35° and beyond.
    if (c.roughness <= 0.02) {
      EXPECT_GT(importance, 0.97);
    }
    EXPECT_GT(accepted, kSamples / 2);
    EXPECT_GT(min_weight, 0.0f);
  }
}

}  // namespace
}  // namespace palletlab::sim
