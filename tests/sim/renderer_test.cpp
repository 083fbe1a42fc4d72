#include "sim/renderer.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cad/extrusion.h"
#include "sim/integrator.h"
#include "tests/cad/test_meshes.h"

namespace palletlab::sim {
namespace {

cad::TriangleMesh Square(double h) {
  return {{{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}}, {{0, 1, 2}, {0, 2, 3}}};
}

using cad::test_meshes::UvSphere;

// A 64 × 64 camera 650 mm above the origin looking straight down, with a mild lens distortion.
scenes::PinholeCamera TopCamera(bool distorted) {
  scenes::PinholeCamera camera;
  camera.width_px = 64;
  camera.height_px = 64;
  camera.intrinsics = {140.0, 140.0, 31.5, 31.5};
  if (distorted) camera.distortion = {-0.2, 0.05, 1e-3, -1e-3, 0.0};
  camera.world_from_cam.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  camera.world_from_cam.translation() << 0, 0, 650;
  return camera;
}

scenes::Light Ambient(double radiance) {
  scenes::Light light;
  light.type = scenes::LightType::kAmbient;
  light.radiance = Eigen::Vector3d::Constant(radiance);
  return light;
}

RenderInput OneObject(const cad::TriangleMesh& mesh,
                      const Eigen::Isometry3d& world_from_object,
                      const scenes::Material& material) {
  RenderInput input;
  input.meshes.push_back(mesh);
  input.objects.push_back({0, world_from_object, material, 0});
  input.render.samples_per_pixel = 1;
  return input;
}

// Closest intersection of a ray with a mesh, by testing every triangle (Möller–Trumbore, double).
std::optional<double> BruteForceHit(const cad::TriangleMesh& mesh,
                                    const Eigen::Vector3d& o,
                                    const Eigen::Vector3d& d) {
  std::optional<double> best;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices_mm[t[0]];
    const Eigen::Vector3d e1 = mesh.vertices_mm[t[1]] - a;
    const Eigen::Vector3d e2 = mesh.vertices_mm[t[2]] - a;
    const Eigen::Vector3d p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-15) continue;
    const Eigen::Vector3d s = o - a;
    const double u = s.dot(p) / det;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    const double dist = e2.dot(q) / det;
    if (u < 0 || v < 0 || u + v > 1 || dist <= 0) continue;
    if (!best || dist < *best) best = dist;
  }
  return best;
}

TEST(Renderer, DepthOfATiltedPlaneIsExactToAHundredthOfAMillimetre) {
  Eigen::Isometry3d world_from_plane = Eigen::Isometry3d::Identity();
  world_from_plane.translation() << 5, -3, 20;
  world_from_plane.rotate(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 0.3, 0).normalized()));
  const scenes::PinholeCamera camera = TopCamera(/*distorted=*/true);
  const RenderedImage image =
      RenderImage(OneObject(Square(2000), world_from_plane, scenes::Material{}), camera, 0);
  const Eigen::Vector3d normal = world_from_plane.linear().col(2);
  const Eigen::Isometry3d cam_from_world = scenes::CamFromWorld(camera);
  double max_error_mm = 0.0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const auto ray = scenes::BackProjectRay(camera, Eigen::Vector2d(x, y));
      ASSERT_TRUE(ray.has_value());
      const double s = normal.dot(world_from_plane.translation() - ray->origin_in_world) /
                       normal.dot(ray->direction_in_world);
      const double z = (cam_from_world * (ray->origin_in_world + s * ray->direction_in_world)).z();
      max_error_mm = std::max(max_error_mm, std::abs(image.depth_mm[y * 64 + x] - z));
      EXPECT_EQ(image.instance_id[y * 64 + x], 0);
    }
  }
  EXPECT_LT(max_error_mm, 0.01);
}

TEST(Renderer, DepthOfATessellatedSphereMatchesExactIntersection) {
  const cad::TriangleMesh sphere = UvSphere(60.0, 48, 96);
  Eigen::Isometry3d world_from_sphere = Eigen::Isometry3d::Identity();
  world_from_sphere.translation() << 4, -6, 30;
  const scenes::PinholeCamera camera = TopCamera(/*distorted=*/false);
  const RenderedImage image =
      RenderImage(OneObject(sphere, world_from_sphere, scenes::Material{}), camera, 0);
  const Eigen::Isometry3d cam_from_world = scenes::CamFromWorld(camera);
  const cad::TriangleMesh sphere_in_world = cad::Transformed(sphere, world_from_sphere);
  int on_sphere = 0;
  double max_error_mm = 0.0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const auto ray = scenes::BackProjectRay(camera, Eigen::Vector2d(x, y));
      const auto s = BruteForceHit(sphere_in_world, ray->origin_in_world, ray->direction_in_world);
      const int k = y * 64 + x;
      if (!s) {
        EXPECT_EQ(image.instance_id[k], -1);
        EXPECT_EQ(image.depth_mm[k], 0.0f);
        continue;
      }
      ++on_sphere;
      EXPECT_EQ(image.instance_id[k], 0);
      const double z = (cam_from_world * (ray->origin_in_world + *s * ray->direction_in_world)).z();
      max_error_mm = std::max(max_error_mm, std::abs(image.depth_mm[k] - z));
    }
  }
  EXPECT_GT(on_sphere, 500);
  EXPECT_LT(max_error_mm, 0.01);
}

// The integrator conserves energy exactly: with the facets' own normals (the default) every sample
// of a white diffuse sphere in a uniform environment returns 1 (cosine sampling cancels the BSDF).
// A white diffuse sphere of 7.5° facets in a uniform environment of radiance 1.
RenderInput WhiteFurnace() {
  scenes::Material white;
  white.albedo = Eigen::Vector3d::Constant(1.0);
  RenderInput input = OneObject(UvSphere(60.0, 24, 48), Eigen::Isometry3d::Identity(), white);
  input.lights = {Ambient(1.0)};
  return input;
}

TEST(Renderer, WhiteFurnaceDiffuseSphereHasRadianceOne) {
  RenderInput input = WhiteFurnace();
  input.render.samples_per_pixel = 4;
  input.render.max_depth = 5;
  input.render.smooth_shading = false;
  const RenderedImage image = RenderImage(input, TopCamera(false), 0);
  double max_error = 0.0;
  int on_sphere = 0;
  for (int k = 0; k < 64 * 64; ++k) {
    for (int c = 0; c < 3; ++c)
      max_error = std::max(max_error, std::abs(image.radiance_rgb[3 * k + c] - 1.0));
    on_sphere += image.instance_id[k] == 0;
  }
  EXPECT_GT(on_sphere, 500);
  EXPECT_LT(max_error, 0.01);
}

// With smooth shading normals a sample is no longer exactly 1 (the light sample's
// density follows the facet, the BSDF the smooth normal), and directions inside the smooth
// hemisphere but into the facet are lost; on a sphere of 7.5° facets the mean stays within
// 0.5 % of 1 (measured: 0.2 % at 256 spp; the noise of single pixels falls as 1 / √spp).
TEST(Renderer, WhiteFurnaceWithSmoothShadingKeepsTheEnergyOnAverage) {
  RenderInput input = WhiteFurnace();
  input.render.samples_per_pixel = 64;
  input.render.adaptive_max_samples_per_pixel = 0;
  input.render.smooth_shading = true;
  const RenderedImage image = RenderImage(input, TopCamera(false), 0);
  double sum = 0.0;
  double max_error = 0.0;
  int on_sphere = 0;
  for (size_t k = 0; k < image.instance_id.size(); ++k) {
    if (image.instance_id[k] != 0) continue;
    ++on_sphere;
    sum += image.radiance_rgb[3 * k];
    max_error = std::max(max_error, std::abs(image.radiance_rgb[3 * k] - 1.0));
  }
  ASSERT_GT(on_sphere, 500);
  EXPECT_NEAR(sum / on_sphere, 1.0, 0.005);
  EXPECT_LT(max_error, 0.1);
}

// A diffuse cylinder of 24 facets lying under a lamp: with its facets' normals each facet is one
// flat shade and the shade jumps from facet to facet; with smooth shading it falls off
// continuously across the cylinder, as on a turned part. (Measured over the middle 60 % of its
// width, away from the silhouettes, where the facets crowd together in the image.)
TEST(Renderer, SmoothShadingRemovesTheStepsBetweenACylindersFacets) {
  Eigen::Isometry3d lying = Eigen::Isometry3d::Identity();
  lying.linear() =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  lying.translation() = Eigen::Vector3d(0.0, 100.0, 0.0);
  scenes::Material grey;
  grey.albedo = Eigen::Vector3d::Constant(0.8);
  RenderInput input = OneObject(cad::test_meshes::Cylinder(100.0, 200.0, 24), lying, grey);
  scenes::Light lamp;
  lamp.type = scenes::LightType::kPoint;
  lamp.position_mm = Eigen::Vector3d(0.0, 0.0, 1500.0);
  lamp.radius_mm = 1.0;
  lamp.radiance = Eigen::Vector3d::Constant(1e5);
  input.lights = {lamp};
  input.render.samples_per_pixel = 16;
  input.render.max_depth = 1;
  // Largest step between neighbouring pixels along the middle row, over the shade's range.
  const auto largest_step = [&](bool smooth) {
    input.render.smooth_shading = smooth;
    const RenderedImage image = RenderImage(input, TopCamera(false), 0);
    double step = 0.0, low = 1e300, high = -1e300;
    // The cylinder spans x = −100 … 100 mm, 140 px / 650 mm: ±21.5 px about the centre 31.5.
    for (int x = 19; x < 44; ++x) {
      const size_t k = size_t{32} * 64 + static_cast<size_t>(x);
      if (image.instance_id[k] != 0 || image.instance_id[k + 1] != 0) continue;
      const double a = image.radiance_rgb[3 * k], b = image.radiance_rgb[3 * (k + 1)];
      step = std::max(step, std::abs(b - a));
      low = std::min({low, a, b});
      high = std::max({high, a, b});
    }
    return step / (high - low);
  };
  const double flat = largest_step(false);
  const double smooth = largest_step(true);
  EXPECT_LT(smooth, 0.5 * flat) << "flat " << flat << ", smooth " << smooth;
}

TEST(Renderer, DiffusePlaneUnderARectangleLightMatchesTheIrradianceIntegral) {
  scenes::Material grey;
  grey.albedo = Eigen::Vector3d::Constant(0.5);
  RenderInput input = OneObject(Square(2000), Eigen::Isometry3d::Identity(), grey);
  scenes::Light panel;
  panel.type = scenes::LightType::kRectangle;
  panel.position_mm = Eigen::Vector3d(250, 0, 300);  // off to the side, out of the camera's view
  panel.normal = -Eigen::Vector3d::UnitZ();
  panel.axis = Eigen::Vector3d::UnitX();
  panel.size_mm = Eigen::Vector2d(200, 100);
  panel.radiance = Eigen::Vector3d::Constant(3.0);
  input.lights = {panel};
  input.render.samples_per_pixel = 64;
  input.render.max_depth = 1;
  const scenes::PinholeCamera camera = TopCamera(false);
  const RenderedImage image = RenderImage(input, camera, 0);

  // E(p) = L ∫ cos θ cos θ' / d² dA over the panel by the midpoint rule at the points the centres
  // of an 8 × 8 block of pixels see; radiance = albedo / π · E. The block mean averages out the
  // Monte Carlo noise of single pixels (4096 paths in all).
  double expected = 0.0;
  double rendered = 0.0;
  constexpr int kGrid = 100;
  for (int y = 28; y < 36; ++y) {
    for (int x = 28; x < 36; ++x) {
      const auto ray = scenes::BackProjectRay(camera, Eigen::Vector2d(x, y));
      const Eigen::Vector3d p =
          ray->origin_in_world +
          (-ray->origin_in_world.z() / ray->direction_in_world.z()) * ray->direction_in_world;
      double irradiance = 0.0;
      for (int i = 0; i < 2 * kGrid; ++i) {
        for (int j = 0; j < kGrid; ++j) {
          const Eigen::Vector3d q(
              250 + ((i + 0.5) / (2 * kGrid) - 0.5) * 200, ((j + 0.5) / kGrid - 0.5) * 100, 300);
          const Eigen::Vector3d v = q - p;
          const double d2 = v.squaredNorm();
          irradiance += 3.0 * (v.z() * v.z() / d2) / d2 * (200.0 * 100.0 / (2 * kGrid * kGrid));
        }
      }
      expected += 0.5 / std::numbers::pi * irradiance / 64;
      rendered += image.radiance_rgb[3 * static_cast<std::size_t>(y * 64 + x)] / 64.0;
    }
  }
  EXPECT_NEAR(rendered, expected, 0.02 * expected);
}

TEST(Renderer, RectangleLightSeenDirectlyHasItsRadiance) {
  RenderInput input = OneObject(Square(2000), Eigen::Isometry3d::Identity(), scenes::Material{});
  scenes::Light panel;
  panel.type = scenes::LightType::kRectangle;
  panel.position_mm = Eigen::Vector3d(0, 0, 200);
  panel.normal = Eigen::Vector3d::UnitZ();  // facing the camera above
  panel.axis = Eigen::Vector3d::UnitX();
  panel.size_mm = Eigen::Vector2d(100, 100);
  panel.radiance = Eigen::Vector3d(2, 3, 4);
  input.lights = {panel};
  input.render.samples_per_pixel = 4;
  const RenderedImage image = RenderImage(input, TopCamera(false), 0);
  for (int y = 28; y < 36; ++y) {
    for (int x = 28; x < 36; ++x) {
      const std::size_t k = static_cast<std::size_t>(y) * 64 + x;
      EXPECT_EQ(image.radiance_rgb[3 * k], 2.0f);
      EXPECT_EQ(image.radiance_rgb[3 * k + 1], 3.0f);
      EXPECT_EQ(image.radiance_rgb[3 * k + 2], 4.0f);
    }
  }
  // The panel is not in the ground truth: the plane below it is.
  EXPECT_EQ(image.instance_id[32 * 64 + 32], 0);
}

RenderInput SteelBlockOnPallet(int samples_per_pixel) {
  scenes::Scene scene = scenes::DefaultScene();
  scene.render.samples_per_pixel = samples_per_pixel;
  cad::ExtrusionOptions block;
  block.outer.polygon_mm = {{-40, -25}, {40, -25}, {40, 25}, {-40, 25}};
  block.height_mm = 30;
  static const cad::TriangleMesh mesh = cad::Extrude(block).mesh;
  Eigen::Isometry3d world_from_block = Eigen::Isometry3d::Identity();
  world_from_block.rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  scenes::ClutterItem can;
  can.shape = scenes::ClutterShape::kCylinder;
  can.size_mm = Eigen::Vector3d(40, 40, 60);
  can.world_from_item.translation() << 80, 60, 30;
  scene.clutter.push_back(can);
  return BuildRenderInput(scene,
                          {{&mesh, world_from_block, *scenes::MaterialPreset("steel")},
                           {&mesh,
                            Eigen::Translation3d(-90, -50, 0) * Eigen::Isometry3d::Identity(),
                            *scenes::MaterialPreset("aluminium")}});
}

TEST(BuildRenderInput, NumbersPalletPartsAndClutterAndSharesMeshes) {
  const RenderInput input = SteelBlockOnPallet(1);
  ASSERT_EQ(input.objects.size(), 4u);
  EXPECT_EQ(input.meshes.size(), 3u);  // pallet, one block mesh for both parts, the can
  EXPECT_EQ(input.objects[0].instance_id, 0);
  EXPECT_EQ(input.objects[1].instance_id, 1);
  EXPECT_EQ(input.objects[2].instance_id, 2);
  EXPECT_EQ(input.objects[3].instance_id, 3);
  EXPECT_EQ(input.objects[1].mesh, input.objects[2].mesh);
  EXPECT_EQ(input.objects[0].material, *scenes::MaterialPreset("pallet"));
  EXPECT_NEAR(cad::BoundingBox(input.meshes[0]).max_mm.z(), 0.0, 1e-12);  // pallet top at z = 0
}

TEST(Renderer, ImageIsBitIdenticalForOneAndTwoThreads) {
  const RenderInput input = SteelBlockOnPallet(4);
  scenes::PinholeCamera camera = scenes::DefaultScene().rig.left;
  camera.width_px = 64;
  camera.height_px = 64;
  camera.intrinsics = {140.0, 140.0, 31.5, 31.5};
  camera.distortion = {-0.1, 0.02, 0, 0, 0};
  const Renderer renderer(input);
  RenderedImage one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = renderer.Render(camera, 1);
  }
  RenderedImage two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = renderer.Render(camera, 1);
  }
  EXPECT_EQ(one.radiance_rgb, two.radiance_rgb);
  EXPECT_EQ(one.pixels, two.pixels);
  EXPECT_EQ(one.depth_mm, two.depth_mm);
  EXPECT_EQ(one.instance_id, two.instance_id);
  EXPECT_EQ(one.stats.scene_rays, two.stats.scene_rays);
  // The parts and the clutter are visible and the image is neither black nor saturated.
  int parts = 0;
  for (const int id : one.instance_id) parts += id >= 1;
  EXPECT_GT(parts, 100);
  double mean = 0.0;
  for (const std::uint8_t p : one.pixels) mean += p;
  mean /= one.pixels.size();
  EXPECT_GT(mean, 10.0);
  EXPECT_LT(mean, 245.0);
}

scenes::PinholeCamera SmallDefaultCamera() {
  scenes::PinholeCamera camera = scenes::DefaultScene().rig.left;
  camera.width_px = 48;
  camera.height_px = 48;
  camera.intrinsics = {110.0, 110.0, 23.5, 23.5};
  return camera;
}

double MeanRadiance(const RenderedImage& image) {
  double sum = 0.0;
  for (const float v : image.radiance_rgb) sum += v;
  return sum / static_cast<double>(image.radiance_rgb.size());
}

TEST(Renderer, RegularisationAndClampLeaveDirectLightingAlone) {
  // With one scattering event there is no vertex after a diffuse one and no indirect light.
  RenderInput input = SteelBlockOnPallet(2);
  input.render.max_depth = 1;
  input.render.regularise_roughness = 0.0;
  input.render.indirect_clamp = 0.0;
  const RenderedImage plain = Renderer(input).Render(SmallDefaultCamera(), 0);
  input.render.regularise_roughness = 0.8;
  input.render.indirect_clamp = 1e-3;
  const RenderedImage filtered = Renderer(input).Render(SmallDefaultCamera(), 0);
  EXPECT_EQ(plain.radiance_rgb, filtered.radiance_rgb);
}

TEST(Renderer, IndirectClampRemovesEnergyAndRegularisationKeepsMostOfIt) {
  RenderInput input = SteelBlockOnPallet(4);
  input.render.regularise_roughness = 0.0;
  input.render.indirect_clamp = 0.0;
  const double unbiased = MeanRadiance(Renderer(input).Render(SmallDefaultCamera(), 0));
  input.render.indirect_clamp = 0.01;
  const double clamped = MeanRadiance(Renderer(input).Render(SmallDefaultCamera(), 0));
  input.render.indirect_clamp = 0.0;
  input.render.regularise_roughness = 0.5;
  const double regularised = MeanRadiance(Renderer(input).Render(SmallDefaultCamera(), 0));
  // A clamp far below the indirect light's level darkens the image; regularisation changes the
  // mean by a few per cent at most (same seed, 4 spp: the difference is mostly noise).
  EXPECT_LT(clamped, 0.99 * unbiased);
  EXPECT_NEAR(regularised, unbiased, 0.05 * unbiased);
}

// Adaptive sampling (RenderSettings::adaptive_max_samples_per_pixel).
std::vector<int> CountsOfOneNoisyPixel(int spp, double sigma_grey, int max_spp) {
  scenes::RenderSettings render;
  render.samples_per_pixel = spp;
  render.adaptive_max_samples_per_pixel = max_spp;
  render.adaptive_noise_grey = 2.0;
  scenes::Sensor sensor;  // 255 grey levels per unit radiance
  // Samples of grey 0.5 everywhere; pixel (3, 2) of a 6 × 5 image has half its samples at
  // 0.5 ± d, a per-sample standard deviation of d (in radiance) about their mean 0.5.
  std::vector<double> sum(30, 0.5 * spp), sum_sq(30, 0.25 * spp);
  const double d = sigma_grey / 255.0;
  sum_sq[2 * 6 + 3] = 0.5 * spp * ((0.5 + d) * (0.5 + d) + (0.5 - d) * (0.5 - d));
  return AdaptiveSampleCounts(render, sensor, 6, 5, sum, sum_sq);
}

TEST(AdaptiveSampleCounts, GiveTheNoisyPixelAndItsNeighboursWholeSetsOfFurtherSamples) {
  // An unbiased variance of 864 grey levels² (d² · 16 / 15), averaged over the 9 pixels whose
  // neighbourhood holds the noisy one: 96, which asks for 96 / 2² = 24 samples, one and a half
  // sets of 16: rounded up to two sets, 32 samples. The other pixels keep their 16.
  const std::vector<int> counts = CountsOfOneNoisyPixel(16, std::sqrt(864.0 * 15.0 / 16.0), 128);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 6; ++x) {
      const bool near = std::abs(x - 3) <= 1 && std::abs(y - 2) <= 1;
      EXPECT_EQ(counts[y * 6 + x], near ? 32 : 16) << x << ", " << y;
    }
  }
  // σ = 96: 9830 / 9 / 2² = 273 samples, 18 sets (288), held to the cap of 128.
  const std::vector<int> capped = CountsOfOneNoisyPixel(16, 96.0, 128);
  const std::vector<int> uncapped = CountsOfOneNoisyPixel(16, 96.0, 1024);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 6; ++x) {
      const bool near = std::abs(x - 3) <= 1 && std::abs(y - 2) <= 1;
      EXPECT_EQ(capped[y * 6 + x], near ? 128 : 16) << x << ", " << y;
      EXPECT_EQ(uncapped[y * 6 + x], near ? 288 : 16) << x << ", " << y;
    }
  }
}

TEST(AdaptiveSampleCounts, RejectsSumsOfTheWrongSize) {
  scenes::RenderSettings render;
  EXPECT_THROW(
      AdaptiveSampleCounts(
          render, scenes::Sensor{}, 6, 5, std::vector<double>(29), std::vector<double>(30)),
      std::invalid_argument);
}

// The mean absolute difference of two renders' radiance over the pixels of instance `id`.
double MeanDifferenceOver(const RenderedImage& a, const RenderedImage& b, int id) {
  double sum = 0.0;
  int n = 0;
  for (size_t k = 0; k < b.instance_id.size(); ++k) {
    if (b.instance_id[k] != id) continue;
    for (int c = 0; c < 3; ++c)
      sum += std::abs(a.radiance_rgb[3 * k + c] - b.radiance_rgb[3 * k + c]);
    n += 3;
  }
  return n > 0 ? sum / n : 0.0;
}

TEST(Renderer, AdaptiveSamplingSpendsItsSamplesOnTheMetalAndLowersItsNoise) {
  RenderInput input = SteelBlockOnPallet(16);
  input.render.adaptive_max_samples_per_pixel = 0;
  const scenes::PinholeCamera camera = SmallDefaultCamera();
  const RenderedImage plain = Renderer(input).Render(camera, 0);
  input.render.adaptive_max_samples_per_pixel = 128;
  input.render.adaptive_noise_grey = 10.0;
  const Renderer adaptive_renderer(input);
  const RenderedImage adaptive = adaptive_renderer.Render(camera, 0);
  input.render.samples_per_pixel = 1024;
  input.render.adaptive_max_samples_per_pixel = 0;
  const RenderedImage reference = Renderer(input).Render(camera, 0);
  const double plain_error = MeanDifferenceOver(plain, reference, 1);
  const double adaptive_error = MeanDifferenceOver(adaptive, reference, 1);
  const double pallet_change = MeanDifferenceOver(adaptive, plain, 0);
  // The steel block (instance 1) is far noisier at 16 spp than the pallet; adaptive sampling
  // halves its error against the reference (measured 0.034 -> 0.011) with fewer than 3 times
  // the samples (2.2: the two blocks fill most of this small view), and the pallet, which needs
  // none, hardly changes.
  EXPECT_LT(adaptive_error, 0.5 * plain_error);
  EXPECT_GT(adaptive.stats.camera_rays, plain.stats.camera_rays);
  EXPECT_LT(adaptive.stats.camera_rays, 3 * plain.stats.camera_rays);
  EXPECT_LT(pallet_change, 0.2 * plain_error);
  // And the image does not depend on the number of threads.
  RenderedImage one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = adaptive_renderer.Render(camera, 0);
  }
  EXPECT_EQ(one.radiance_rgb, adaptive.radiance_rgb);
  EXPECT_EQ(one.stats.camera_rays, adaptive.stats.camera_rays);
}

TEST(Renderer, AdaptiveSamplingChangesNothingWhereNoPixelAsksForMore) {
  RenderInput input = SteelBlockOnPallet(4);
  input.render.adaptive_max_samples_per_pixel = 0;
  const RenderedImage off = Renderer(input).Render(SmallDefaultCamera(), 0);
  EXPECT_EQ(off.stats.camera_rays, 4 * 48 * 48);
  // On, but with a target no pixel misses: both passes run, and the image is the plain one.
  input.render.adaptive_max_samples_per_pixel = 64;
  input.render.adaptive_noise_grey = 1e6;
  const RenderedImage satisfied = Renderer(input).Render(SmallDefaultCamera(), 0);
  EXPECT_EQ(satisfied.radiance_rgb, off.radiance_rgb);
  EXPECT_EQ(satisfied.stats.camera_rays, off.stats.camera_rays);
  // A cap below the base count asks for nothing either (and is no error).
  scenes::RenderSettings render = input.render;
  render.adaptive_max_samples_per_pixel = 2;
  render.adaptive_noise_grey = 1e-3;
  std::vector<double> sum(30, 2.0), sum_sq(30, 4.0);
  sum_sq[7] = 9.0;
  for (const int n : AdaptiveSampleCounts(render, scenes::Sensor{}, 6, 5, sum, sum_sq)) {
    EXPECT_EQ(n, 4);
  }
}

TEST(PathTracerOptions, CheckNamesBadRegularisationAndClamp) {
  PathTracerOptions options;
  options.regularise_roughness = 1.5f;
  EXPECT_THROW(
      {
        try {
          options.Check();
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("regularise_roughness"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  options = PathTracerOptions{};
  options.indirect_clamp = -1.0f;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::sim
