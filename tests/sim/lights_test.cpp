#include "sim/lights.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

#include "sim/sampling.h"

namespace palletlab::sim {
namespace {

constexpr double kPi = std::numbers::pi;

scenes::Light Tube() {
  scenes::Light tube;
  tube.type = scenes::LightType::kTube;
  tube.position_mm = Eigen::Vector3d(0, 300, 900);
  tube.axis = Eigen::Vector3d::UnitX();
  tube.radius_mm = 13.0;
  tube.length_mm = 1200.0;
  return tube;
}

scenes::Light Rectangle() {
  scenes::Light rect;
  rect.type = scenes::LightType::kRectangle;
  rect.position_mm = Eigen::Vector3d(50, -20, 700);
  rect.normal = Eigen::Vector3d(0.1, 0, -1).normalized();
  rect.axis = Eigen::Vector3d::UnitY();
  rect.size_mm = Eigen::Vector2d(300, 100);
  return rect;
}

scenes::Light Sphere() {
  scenes::Light led;
  led.type = scenes::LightType::kPoint;
  led.position_mm = Eigen::Vector3d(-100, 40, 500);
  led.radius_mm = 2.5;
  return led;
}

// E[1 / pdf] over light samples is the solid angle the light subtends; every sampled direction
// must hit the light where Sample says, with the density Pdf reports (to 1e-3, except for at most
// 0.5 % of samples at the silhouette of a tube, where float cosines near 0 are ill-conditioned).
double SolidAngleBySampling(const LightSet& lights, const Eigen::Vector3d& point, int n) {
  double sum = 0.0;
  int pdf_mismatches = 0;
  for (int i = 0; i < n; ++i) {
    PixelSampler sampler(4, 0, i, 0);
    const auto s =
        lights.Sample(0, point, Eigen::Vector3d::UnitZ(), {sampler.Next1D(), sampler.Next1D()});
    if (!s) continue;
    const auto hit = lights.IntersectEmitters(Ray{point, s->wi}, 1e30);
    EXPECT_TRUE(hit.has_value()) << "sample " << i;
    if (!hit) continue;
    EXPECT_NEAR(hit->t, s->distance_mm, 1e-6 * s->distance_mm);
    const float pdf = lights.Pdf(0, point, Eigen::Vector3d::UnitZ(), s->wi, hit->t);
    pdf_mismatches += std::abs(pdf - s->pdf) > 1e-3 * s->pdf;
    sum += 1.0 / s->pdf;
  }
  EXPECT_LE(pdf_mismatches, n / 200);
  return sum / n;
}

TEST(LightSet, SphereSamplesCoverItsSolidAngle) {
  const LightSet lights({Sphere()});
  const Eigen::Vector3d point(0, 0, 0);
  const double d = (Sphere().position_mm - point).norm();
  const double r = Sphere().radius_mm;
  const double expected = 2 * kPi * (1 - std::sqrt(1 - r * r / (d * d)));
  EXPECT_NEAR(SolidAngleBySampling(lights, point, 20000), expected, 1e-6 * expected);
}

TEST(LightSet, RectangleSamplesCoverItsSolidAngle) {
  const LightSet lights({Rectangle()});
  const Eigen::Vector3d point(10, 5, 0);
  // Reference: the solid angle by a fine midpoint rule over the rectangle.
  const scenes::Light l = Rectangle();
  const Eigen::Vector3d n = l.normal;
  const Eigen::Vector3d e1 = (l.axis - l.axis.dot(n) * n).normalized();
  const Eigen::Vector3d e2 = n.cross(e1);
  double expected = 0.0;
  constexpr int kGrid = 300;
  const double cell = l.size_mm.prod() / (kGrid * kGrid);
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const Eigen::Vector3d q = l.position_mm + ((i + 0.5) / kGrid - 0.5) * l.size_mm.x() * e1 +
                                ((j + 0.5) / kGrid - 0.5) * l.size_mm.y() * e2;
      const Eigen::Vector3d v = q - point;
      expected += cell * std::abs(n.dot(v.normalized())) / v.squaredNorm();
    }
  }
  EXPECT_NEAR(SolidAngleBySampling(lights, point, 200000), expected, 0.01 * expected);
}

TEST(LightSet, TubeSamplesCoverItsSolidAngle) {
  const LightSet lights({Tube()});
  const Eigen::Vector3d point(30, -40, 0);
  // Reference: uniform sampling of directions in the upper hemisphere that hit the tube.
  double hits = 0.0;
  constexpr int kSamples = 2000000;
  for (int i = 0; i < kSamples; ++i) {
    PixelSampler sampler(8, 0, i, 0);
    const double z = sampler.NextDouble();
    const double phi = 2 * kPi * sampler.NextDouble();
    const double rho = std::sqrt(1 - z * z);
    const Eigen::Vector3d w(rho * std::cos(phi), rho * std::sin(phi), z);
    if (lights.IntersectEmitters(Ray{point, w}, 1e30)) hits += 1.0;
  }
  const double expected = 2 * kPi * hits / kSamples;
  EXPECT_NEAR(SolidAngleBySampling(lights, point, 100000), expected, 0.02 * expected);
}

// ∫ f(q, n) dA over the half of `tube`'s surface that faces `point` (φ within ±acos(r / d⊥) of
// the direction to the point), by the midpoint rule on a grid × grid raster of (φ, z); q is the
// surface point, n its outward normal.
template <typename Integrand>
double IntegrateOverFacingTube(const scenes::Light& tube,
                               const Eigen::Vector3d& point,
                               int grid,
                               const Integrand& f) {
  const Eigen::Vector3d a = tube.axis.normalized();
  const Eigen::Vector3d v = point - tube.position_mm;
  const Eigen::Vector3d perp = v - v.dot(a) * a;
  const double d_perp = perp.norm();
  const Eigen::Vector3d e1 = perp / d_perp;
  const Eigen::Vector3d e2 = a.cross(e1);
  const double phi_max = std::acos(tube.radius_mm / d_perp);
  const double dphi = 2 * phi_max / grid;
  const double dz = tube.length_mm / grid;
  double sum = 0.0;
  for (int i = 0; i < grid; ++i) {
    const double phi = -phi_max + (i + 0.5) * dphi;
    const Eigen::Vector3d n = std::cos(phi) * e1 + std::sin(phi) * e2;
    for (int j = 0; j < grid; ++j) {
      const double z = -0.5 * tube.length_mm + (j + 0.5) * dz;
      sum += f(Eigen::Vector3d(tube.position_mm + z * a + tube.radius_mm * n), n);
    }
  }
  return sum * tube.radius_mm * dphi * dz;
}

// Integrates Pdf (solid angle) over the part of the tube's surface the point sees, converted to
// area density by cos_l / d².
double TubePdfIntegral(const LightSet& lights, const Eigen::Vector3d& point, int grid) {
  return IntegrateOverFacingTube(
      Tube(), point, grid, [&](const Eigen::Vector3d& q, const Eigen::Vector3d& n) {
        const Eigen::Vector3d to_q = q - point;
        const double t = to_q.norm();
        const Eigen::Vector3d wi = to_q / t;
        const double cos_l = -n.dot(wi);
        if (!(cos_l > 0.0)) return 0.0;
        return lights.Pdf(0, point, Eigen::Vector3d::UnitZ(), wi, t) * cos_l / (t * t);
      });
}

TEST(LightSet, TubePdfIntegratesToOneOverTheVisibleSurface) {
  const LightSet lights({Tube()});
  // Under the tube, off to the side, beyond one end (axially outside the tube), and close.
  for (const Eigen::Vector3d& point : {Eigen::Vector3d(30, -40, 0),
                                       Eigen::Vector3d(-450, 600, 100),
                                       Eigen::Vector3d(1100, 200, -50),
                                       Eigen::Vector3d(0, 300, 850)}) {
    EXPECT_NEAR(TubePdfIntegral(lights, point, 600), 1.0, 2e-3) << point.transpose();
  }
}

// The axial coordinates of samples (where the sampled direction hits the tube) against the
// density LightSet promises: the fraction of samples between two axial positions is the fraction
// of Δx, x = sin θ = s / √(h² + s²) between them (s from the point's foot on the axis).
TEST(LightSet, TubeSamplesFollowTheSineOfTheAngleAlongTheAxis) {
  const LightSet lights({Tube()});
  const scenes::Light l = Tube();
  for (const Eigen::Vector3d& point :
       {Eigen::Vector3d(30, -40, 0), Eigen::Vector3d(1100, 200, -50)}) {
    const Eigen::Vector3d v = point - l.position_mm;
    const double z_point = v.x();  // the axis is x
    const double h2 =
        (v - z_point * Eigen::Vector3d::UnitX()).squaredNorm() - l.radius_mm * l.radius_mm;
    const auto sine = [&](double z) {
      return (z - z_point) / std::sqrt(h2 + (z - z_point) * (z - z_point));
    };
    const double span = sine(0.5 * l.length_mm) - sine(-0.5 * l.length_mm);
    constexpr int kBins = 24;
    constexpr int kSamples = 48000;
    std::vector<int> counts(kBins, 0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    for (int i = 0; i < kSamples; ++i) {
      const auto s =
          lights.Sample(0, point, Eigen::Vector3d::UnitZ(), {uniform(rng), uniform(rng)});
      ASSERT_TRUE(s.has_value());
      const double z = (point + s->distance_mm * s->wi - l.position_mm).x();
      const int bin = std::clamp(static_cast<int>((z / l.length_mm + 0.5) * kBins), 0, kBins - 1);
      ++counts[bin];
    }
    for (int b = 0; b < kBins; ++b) {
      const double z0 = (static_cast<double>(b) / kBins - 0.5) * l.length_mm;
      const double z1 = (static_cast<double>(b + 1) / kBins - 0.5) * l.length_mm;
      const double p = (sine(z1) - sine(z0)) / span;
      const double expected = p * kSamples;
      // 4.5 binomial standard deviations.
      EXPECT_NEAR(counts[b], expected, 4.5 * std::sqrt(expected * (1 - p)))
          << "bin " << b << " at " << point.transpose();
    }
  }
}

// Other strategies for the axial coordinate, as references for the variance comparison, with the
// arc by cos φ as LightSet samples it.
enum class Axial { kUniformLength, kUniformAngle };

// The irradiance weight cos_r / pdf of one sample of `axial` (0 below the receiver's horizon).
double ReferenceWeight(Axial axial,
                       const Eigen::Vector3d& point,
                       const Eigen::Vector3d& normal,
                       const Eigen::Vector2d& u) {
  const scenes::Light l = Tube();
  const Eigen::Vector3d a = l.axis.normalized();
  const Eigen::Vector3d v = point - l.position_mm;
  const double z_point = v.dot(a);
  const Eigen::Vector3d perp = v - z_point * a;
  const double d_perp = perp.norm();
  const double sin_beta = std::sqrt(1 - l.radius_mm * l.radius_mm / (d_perp * d_perp));
  const double sin_phi = (2 * u.y() - 1) * sin_beta;
  const double cos_phi = std::sqrt(1 - sin_phi * sin_phi);
  const Eigen::Vector3d e1 = perp / d_perp;
  const Eigen::Vector3d n = cos_phi * e1 + sin_phi * a.cross(e1);
  double z = 0.0, pdf_z = 0.0;
  if (axial == Axial::kUniformLength) {
    z = (u.x() - 0.5) * l.length_mm;
    pdf_z = 1.0 / l.length_mm;
  } else {
    // s = h tan θ, θ uniform between the ends.
    const double h = d_perp * sin_beta;
    const double theta0 = std::atan((-0.5 * l.length_mm - z_point) / h);
    const double theta1 = std::atan((0.5 * l.length_mm - z_point) / h);
    const double s = h * std::tan(theta0 + u.x() * (theta1 - theta0));
    z = z_point + s;
    pdf_z = h / ((theta1 - theta0) * (h * h + s * s));
  }
  const Eigen::Vector3d q = l.position_mm + z * a + l.radius_mm * n;
  const Eigen::Vector3d to_q = q - point;
  const double d2 = to_q.squaredNorm();
  const Eigen::Vector3d wi = to_q / std::sqrt(d2);
  const double cos_l = -n.dot(wi);
  const double pdf = d2 * pdf_z * cos_phi / (2 * sin_beta * l.radius_mm * cos_l);
  return std::max(0.0, normal.dot(wi)) / pdf;
}

// Irradiance E = ∫ L cos_r dω from a tube of unit radiance: LightSet's estimator Σ cos_r / pdf
// and those of uniform-length and uniform-angle sampling (same random numbers) against a
// midpoint-rule reference over the visible surface (within 5 standard errors), and their
// variances (measured: LightSet 0.06–0.09 × uniform length, uniform angle 0.21–0.27 ×).
TEST(LightSet, TubeIrradianceEstimatorIsUnbiasedWithLowerVariance) {
  scenes::Light tube = Tube();
  tube.radiance = Eigen::Vector3d::Ones();
  const LightSet lights({tube});
  const Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  for (const Eigen::Vector3d& point : {Eigen::Vector3d(30, -40, 0),
                                       Eigen::Vector3d(-450, 600, 100),
                                       Eigen::Vector3d(500, 250, 300)}) {
    // Reference by the midpoint rule in (φ, z).
    const double reference = IntegrateOverFacingTube(
        tube, point, 800, [&](const Eigen::Vector3d& q, const Eigen::Vector3d& n) {
          const Eigen::Vector3d to_q = q - point;
          const double d2 = to_q.squaredNorm();
          const Eigen::Vector3d wi = to_q / std::sqrt(d2);
          return std::max(0.0, -n.dot(wi)) * std::max(0.0, normal.dot(wi)) / d2;
        });
    constexpr int kSamples = 40000;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    // Sums of weights and squared weights: LightSet, uniform length, uniform angle.
    std::array<double, 3> sum{}, sum2{};
    for (int i = 0; i < kSamples; ++i) {
      const Eigen::Vector2d u(uniform(rng), uniform(rng));
      const auto s = lights.Sample(0, point, normal, u.cast<float>());
      const std::array<double, 3> x = {
          s ? s->radiance[0] * std::max(0.0, normal.dot(s->wi)) / s->pdf : 0.0,
          ReferenceWeight(Axial::kUniformLength, point, normal, u),
          ReferenceWeight(Axial::kUniformAngle, point, normal, u)};
      for (int k = 0; k < 3; ++k) {
        sum[k] += x[k];
        sum2[k] += x[k] * x[k];
      }
    }
    std::array<double, 3> variance{};
    for (int k = 0; k < 3; ++k) {
      const double mean = sum[k] / kSamples;
      variance[k] = sum2[k] / kSamples - mean * mean;
      EXPECT_NEAR(mean, reference, 5 * std::sqrt(variance[k] / kSamples))
          << "estimator " << k << " at " << point.transpose();
    }
    EXPECT_LT(variance[0], 0.2 * variance[1]) << point.transpose();
    EXPECT_LT(variance[0], 0.5 * variance[2]) << point.transpose();
    std::cerr << "tube irradiance at " << point.transpose() << ": reference " << reference
              << "; relative standard deviation per sample " << std::sqrt(variance[0]) / reference
              << " (sin θ uniform), " << std::sqrt(variance[1]) / reference << " (uniform length), "
              << std::sqrt(variance[2]) / reference
              << " (θ uniform); variance ratios to uniform length " << variance[0] / variance[1]
              << ", " << variance[2] / variance[1] << "\n";
  }
}

TEST(LightSet, RectangleEmitsOnlyOnItsFront) {
  const LightSet lights({Rectangle()});
  const auto front =
      lights.IntersectEmitters(Ray{Eigen::Vector3d(50, -20, 0), Eigen::Vector3d::UnitZ()}, 1e30);
  ASSERT_TRUE(front.has_value());
  EXPECT_GT(front->radiance[0], 0.0f);
  const auto back = lights.IntersectEmitters(
      Ray{Eigen::Vector3d(50, -20, 1500), -Eigen::Vector3d::UnitZ()}, 1e30);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->radiance[0], 0.0f);
  EXPECT_FALSE(
      lights.Sample(0, Eigen::Vector3d(50, -20, 1500), Eigen::Vector3d::UnitZ(), {0.5f, 0.5f}));
}

TEST(LightSet, AmbientLightsMergeIntoOneEnvironment) {
  scenes::Light a;
  a.type = scenes::LightType::kAmbient;
  a.radiance = Eigen::Vector3d(0.1, 0.2, 0.3);
  scenes::Light b = a;
  b.radiance = Eigen::Vector3d(1, 1, 1);
  const LightSet lights({a, Tube(), b});
  ASSERT_EQ(lights.Size(), 2);
  ASSERT_GE(lights.Environment(), 0);
  EXPECT_NEAR(lights.EnvironmentRadiance()[2], 1.3f, 1e-6f);
  EXPECT_NEAR(lights.PickProbability(0) + lights.PickProbability(1), 1.0f, 1e-6f);
  EXPECT_GE(lights.PickProbability(0), 0.05f - 1e-6f);
}

}  // namespace
}  // namespace palletlab::sim
