#include "sim/lights.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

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
