// Issue 5 validation of materials in whole renders (the BSDFs alone are tested in
// materials_test.cpp): the highlight of an anisotropic rough conductor stretches across its grain
// and turns with the part; a glass ball lets light through and refracts it (it inverts the
// scene behind it like a ball lens); light reaches a floor under glass slabs straight through
// them, Russian roulette spares paths inside glass, and highlights in glass are smooth at few
// samples.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <vector>

#include "sim/renderer.h"
#include "sim/sensor.h"
#include "tests/cad/test_meshes.h"

namespace palletlab::sim {
namespace {

constexpr double kPi = std::numbers::pi;

cad::TriangleMesh Rectangle(double x0, double x1, double y0, double y1) {
  return {{{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}}, {{0, 1, 2}, {0, 2, 3}}};
}

using cad::test_meshes::UvSphere;

// A camera 650 mm above the origin looking straight down: image x along world +x, image y along
// world −y.
scenes::PinholeCamera TopCamera(int side_px, double focal_px) {
  scenes::PinholeCamera camera;
  camera.width_px = side_px;
  camera.height_px = side_px;
  camera.intrinsics = {focal_px, focal_px, 0.5 * (side_px - 1), 0.5 * (side_px - 1)};
  camera.world_from_cam.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  camera.world_from_cam.translation() << 0, 0, 650;
  return camera;
}

std::vector<double> Luminances(const RenderedImage& image) {
  std::vector<double> values(static_cast<size_t>(image.width) * image.height);
  for (size_t i = 0; i < values.size(); ++i) {
    values[i] = Luminance(
        image.radiance_rgb[3 * i], image.radiance_rgb[3 * i + 1], image.radiance_rgb[3 * i + 2]);
  }
  return values;
}

// Shape of the region above half the peak: the square root of the ratio of its second moments
// along image y and image x (> 1: stretched along y).
double HighlightElongationYOverX(const RenderedImage& image) {
  const std::vector<double> value = Luminances(image);
  double peak = 0.0;
  for (const double v : value) peak = std::max(peak, v);
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (value[static_cast<size_t>(y) * image.width + x] < 0.5 * peak) continue;
      n += 1;
      sx += x;
      sy += y;
      sxx += static_cast<double>(x) * x;
      syy += static_cast<double>(y) * y;
    }
  }
  const double var_x = sxx / n - (sx / n) * (sx / n);
  const double var_y = syy / n - (sy / n) * (sy / n);
  return std::sqrt(var_y / var_x);
}

// A large conductor plate on z = 0 whose x axis (the grain) is turned by yaw about z, lit by a
// small sphere light beside the camera; the image holds only the plate's highlight.
RenderedImage PlateHighlight(double anisotropy, double yaw_rad) {
  scenes::Material metal = *scenes::MaterialPreset("aluminium");
  metal.roughness = 0.05;
  metal.anisotropy = anisotropy;
  Eigen::Isometry3d world_from_plate = Eigen::Isometry3d::Identity();
  world_from_plate.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  RenderInput input;
  input.meshes.push_back(Rectangle(-400, 400, -400, 400));
  input.objects.push_back({0, world_from_plate, metal, 0});
  scenes::Light bulb;
  bulb.type = scenes::LightType::kPoint;
  bulb.position_mm = Eigen::Vector3d(30, 0, 650);
  bulb.radius_mm = 3.0;
  bulb.radiance = Eigen::Vector3d::Constant(100.0);
  input.lights.push_back(bulb);
  input.render.samples_per_pixel = 16;
  input.render.max_depth = 2;
  return RenderImage(input, TopCamera(96, 140.0), 0);
}

TEST(AnisotropicConductor, HighlightStretchesAcrossTheGrainAndTurnsWithThePart) {
  // Isotropic: a round highlight (up to the slight foreshortening of the light's offset).
  const double isotropic = HighlightElongationYOverX(PlateHighlight(0.0, 0.0));
  EXPECT_NEAR(isotropic, 1.0, 0.2);
  // Grain (machining marks) along the plate's x axis = image x: α along x is α (1 − a), across
  // it α / (1 − a); for a = 0.5 the highlight's ellipse is (1 − a)⁻² = 4 times longer across
  // the marks (the sampled half-maximum region comes out a little rounder).
  const double along_x = HighlightElongationYOverX(PlateHighlight(0.5, 0.0));
  EXPECT_GT(along_x, 2.5);
  EXPECT_LT(along_x, 5.0);
  // The part turned by 90°: the grain along world y, the highlight stretched along image x.
  const double along_y = HighlightElongationYOverX(PlateHighlight(0.5, 0.5 * kPi));
  EXPECT_GT(1.0 / along_y, 2.5);
  EXPECT_LT(1.0 / along_y, 5.0);
  std::cout << "highlight elongation y/x: isotropic " << isotropic << ", grain along x " << along_x
            << ", grain along y " << along_y << "\n";
}

// A glass ball of radius 20 mm, centre 40 mm above a floor that is white for x < 0 and black for
// x > 0, seen from above under uniform ambient light. A ball lens of index 1.5 focuses at 1.5 R
// from its centre, nearer than the floor (2 R), so paraxial rays cross the axis: through the ball
// the white half appears on the right and the black on the left — the inverse of the floor around
// it. Glass that only blocked light would show black; glass that let light straight through would
// show the floor unchanged.
TEST(Glass, BallLetsLightThroughAndInvertsTheFloorBehindIt) {
  RenderInput input;
  input.meshes.push_back(Rectangle(-400, 0, -400, 400));
  input.meshes.push_back(Rectangle(0, 400, -400, 400));
  input.meshes.push_back(UvSphere(20.0, 64, 128));
  scenes::Material white;
  white.albedo = Eigen::Vector3d::Constant(0.8);
  scenes::Material black;
  black.albedo = Eigen::Vector3d::Constant(0.02);
  Eigen::Isometry3d world_from_ball = Eigen::Isometry3d::Identity();
  world_from_ball.translation() = Eigen::Vector3d(0, 0, 40);
  input.objects.push_back({0, Eigen::Isometry3d::Identity(), white, 0});
  input.objects.push_back({1, Eigen::Isometry3d::Identity(), black, 1});
  input.objects.push_back({2, world_from_ball, *scenes::MaterialPreset("glass"), 2});
  scenes::Light ambient;
  ambient.type = scenes::LightType::kAmbient;
  input.lights.push_back(ambient);
  input.render.samples_per_pixel = 16;
  input.render.max_depth = 12;
  constexpr int kSide = 96;
  constexpr double kFocalPx = 1000.0;
  const RenderedImage image = RenderImage(input, TopCamera(kSide, kFocalPx), 0);
  const std::vector<double> value = Luminances(image);

  // The ball's image: centre (47.5, 47.5), radius 1000 · 20 / 590 ≈ 34 px (its equator is at
  // 610 mm; the silhouette of a sphere seen from 610 mm is a bit smaller, ≈ 33.9 px).
  const double centre = 0.5 * (kSide - 1);
  const double radius_px = kFocalPx * 20.0 / 610.0;
  // Mean radiance over a vertical band |y − centre| < 0.3 r at x − centre in [x0, x1] · r,
  // counting pixels inside (or outside) the ball's image.
  const auto band = [&](double x0, double x1, bool inside_ball) {
    double sum = 0;
    int n = 0;
    for (int y = 0; y < kSide; ++y) {
      for (int x = 0; x < kSide; ++x) {
        const double dx = (x - centre) / radius_px, dy = (y - centre) / radius_px;
        if (std::abs(dy) > 0.3 || dx < x0 || dx > x1) continue;
        if ((std::hypot(dx, dy) < 0.9) != inside_ball) continue;
        const std::int32_t id = image.instance_id[static_cast<size_t>(y) * kSide + x];
        if (inside_ball && id != 2) continue;
        sum += value[static_cast<size_t>(y) * kSide + x];
        ++n;
      }
    }
    EXPECT_GT(n, 10);
    return sum / std::max(n, 1);
  };
  const double floor_left = band(-1.4, -1.15, false);
  const double floor_right = band(1.15, 1.4, false);
  const double ball_left = band(-0.6, -0.2, true);
  const double ball_right = band(0.2, 0.6, true);
  std::cout << "floor left " << floor_left << " right " << floor_right << "; through the ball left "
            << ball_left << " right " << ball_right << "\n";
  EXPECT_GT(floor_left, 5.0 * floor_right);  // the floor: white on the left
  EXPECT_GT(ball_right, 3.0 * ball_left);    // through the ball: white on the right
  // Transparent: the white seen through the ball keeps most of its radiance (two Fresnel losses
  // of ≈ 4 % each at near-normal incidence, the ball's shadow on the floor, lens vignetting).
  EXPECT_GT(ball_right, 0.4 * floor_left);
}

// Glass slabs (2 mm thick, glass preset, index 1.5) stacked 10 mm apart above the half x < 0 of a
// grey floor, lit by a small sphere light above and beside the camera (its reflection in the
// slabs is not in view); no ambient light. Compares the floor seen through the slabs with the
// bare floor at x > 0, both away from the slabs' edge.
struct FloorThroughGlass {
  double mean_ratio = 0.0;      // mean radiance through the slabs / mean of the bare floor
  double dark_fraction = 0.0;   // of the pixels through the slabs, those below half that mean
  double black_fraction = 0.0;  // ... and those that are exactly black
};

FloorThroughGlass RenderFloorThroughGlass(int slabs,
                                          bool straight_through,
                                          int roulette_start_depth,
                                          int spp) {
  RenderInput input;
  input.meshes.push_back(Rectangle(-400, 400, -400, 400));
  input.meshes.push_back(cad::test_meshes::Box(Eigen::Vector3d(300, 300, 2)));
  scenes::Material grey;
  grey.albedo = Eigen::Vector3d::Constant(0.5);
  input.objects.push_back({0, Eigen::Isometry3d::Identity(), grey, 0});
  for (int k = 0; k < slabs; ++k) {
    Eigen::Isometry3d world_from_slab = Eigen::Isometry3d::Identity();
    world_from_slab.translation() = Eigen::Vector3d(-150, 0, 20 + 10 * k);
    input.objects.push_back({1, world_from_slab, *scenes::MaterialPreset("glass"), 1 + k});
  }
  scenes::Light bulb;
  bulb.type = scenes::LightType::kPoint;
  bulb.position_mm = Eigen::Vector3d(0, 300, 600);
  bulb.radius_mm = 5.0;
  bulb.radiance = Eigen::Vector3d::Constant(3000.0);
  input.lights.push_back(bulb);
  input.render.samples_per_pixel = spp;
  input.render.max_depth = 2 * slabs + 3;
  input.render.roulette_start_depth = roulette_start_depth;
  input.render.regularise_roughness = 0.0;
  input.render.indirect_clamp = 0.0;
  input.render.straight_through_glass = straight_through;
  constexpr int kSide = 64;
  const RenderedImage image = RenderImage(input, TopCamera(kSide, 100.0), 0);
  const std::vector<double> value = Luminances(image);
  // The camera sees x in about ±200 mm at the slabs: columns 4–23 lie over the slabs, 40–59
  // over the bare floor.
  std::vector<double> under;
  double bare = 0;
  int n_bare = 0;
  for (int y = 12; y < kSide - 12; ++y) {
    for (int x = 4; x < 24; ++x) under.push_back(value[static_cast<size_t>(y) * kSide + x]);
    for (int x = 40; x < 60; ++x, ++n_bare) bare += value[static_cast<size_t>(y) * kSide + x];
  }
  bare /= n_bare;
  FloorThroughGlass result;
  for (const double v : under) {
    result.mean_ratio += v / bare / under.size();
    result.dark_fraction += (v < 0.5 * bare) / static_cast<double>(under.size());
    result.black_fraction += (v == 0.0) / static_cast<double>(under.size());
  }
  return result;
}

// Straight-through glass (RenderSettings::straight_through_glass): the floor under a slab is
// lit through it, and seen through it, each way losing the two walls' Fresnel reflectance,
// about 4 % each near normal incidence: 0.96⁴ ≈ 0.85 of the bare floor. Without it, light
// sampling cannot see the bulb through the slab and the floor under it is lit only by the rare
// BSDF-sampled paths that hit the bulb (the bulb subtends a hundred-thousandth of the
// hemisphere): nearly every pixel is dark, a few are fireflies.
TEST(Glass, ThinSlabPassesLightToTheFloorUnderIt) {
  const FloorThroughGlass through = RenderFloorThroughGlass(1, true, 3, 64);
  const FloorThroughGlass exact = RenderFloorThroughGlass(1, false, 3, 64);
  std::cout << "floor under a glass slab / bare floor: straight through " << through.mean_ratio
            << " (dark pixels " << through.dark_fraction << "), refracted paths only "
            << exact.mean_ratio << " (dark pixels " << exact.dark_fraction << ")\n";
  EXPECT_NEAR(through.mean_ratio, std::pow(0.96, 4), 0.04);
  EXPECT_EQ(through.dark_fraction, 0.0);
  EXPECT_GT(exact.dark_fraction, 0.9);
}

// Inside glass the throughput is 1 / 1.5² of what it will be outside (refraction scales
// radiance); Russian roulette must not read that as lost energy. With the roulette from the
// first vertex, one sample per pixel, through two slabs: a path is lost only where a wall
// reflects it (four walls, a few % each), not killed inside the glass 56 % of the time.
TEST(Glass, RouletteDoesNotKillPathsInsideGlass) {
  const FloorThroughGlass image = RenderFloorThroughGlass(2, true, 0, 1);
  std::cout << "two slabs, roulette from depth 0, 1 spp: floor through glass / bare floor "
            << image.mean_ratio << ", black pixels " << image.black_fraction << "\n";
  EXPECT_LT(image.black_fraction, 0.3);
}

// One glass interface (a rectangle: what lies below is glass) over a black floor seen from
// above, under a large panel light above the camera: the panel's reflection fills the image
// with F L, F ≈ 4 % at normal incidence. Sampled, a reflection is picked by 4 % of the samples,
// and 4 samples leave most pixels black; the mirror ray traced at every glass vertex gives each
// pixel the expectation.
TEST(Glass, HighlightsAreSmoothAtFewSamples) {
  RenderInput input;
  input.meshes.push_back(Rectangle(-400, 400, -400, 400));
  input.meshes.push_back(Rectangle(-300, 300, -300, 300));
  scenes::Material black;
  black.albedo = Eigen::Vector3d::Zero();
  input.objects.push_back({0, Eigen::Isometry3d::Identity(), black, 0});
  Eigen::Isometry3d world_from_slab = Eigen::Isometry3d::Identity();
  world_from_slab.translation() = Eigen::Vector3d(0, 0, 20);
  input.objects.push_back({1, world_from_slab, *scenes::MaterialPreset("glass"), 1});
  scenes::Light panel;
  panel.type = scenes::LightType::kRectangle;
  panel.position_mm = Eigen::Vector3d(0, 0, 1000);
  panel.normal = Eigen::Vector3d(0, 0, -1);
  panel.size_mm = Eigen::Vector2d(2000, 2000);
  panel.radiance = Eigen::Vector3d::Constant(1.0);
  input.lights.push_back(panel);
  input.render.samples_per_pixel = 4;
  input.render.max_depth = 6;
  constexpr int kSide = 32;
  const RenderedImage image = RenderImage(input, TopCamera(kSide, 100.0), 0);
  const std::vector<double> value = Luminances(image);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int y = 8; y < kSide - 8; ++y) {
    for (int x = 8; x < kSide - 8; ++x, ++n) {
      const double v = value[static_cast<size_t>(y) * kSide + x];
      sum += v;
      sum2 += v * v;
    }
  }
  const double mean = sum / n;
  const double spread = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
  std::cout << "highlight in glass at 4 spp: mean " << mean << " (F at normal incidence 0.04), "
            << "relative spread " << spread / mean << "\n";
  EXPECT_NEAR(mean, 0.04, 0.002);
  EXPECT_LT(spread, 0.02 * mean);
}

}  // namespace
}  // namespace palletlab::sim
