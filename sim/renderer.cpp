#include "sim/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#if defined(__SSE3__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

#include "cad/extrusion.h"
#include "sim/embree_scene.h"
#include "sim/integrator.h"
#include "sim/lights.h"
#include "sim/materials.h"
#include "sim/sampling.h"
#include "sim/sensor.h"

namespace palletlab::sim {
namespace {

cad::TriangleMesh ShiftedZ(const cad::TriangleMesh& mesh, double dz_mm) {
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation().z() = dz_mm;
  return cad::Transformed(mesh, shift);
}

cad::SectionLoop Rectangle(const Eigen::Vector2d& size_mm) {
  const double hx = 0.5 * size_mm.x();
  const double hy = 0.5 * size_mm.y();
  cad::SectionLoop loop;
  loop.polygon_mm = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
  return loop;
}

// A permutation s ↦ (a s + b) mod n of a pixel's samples over n strata, a coprime to n, drawn
// from `sampler`.
// With a reduced mod n, a s + b < n² + n: in 32-bit unsigned arithmetic up to n = 2¹⁶ − 1 (any spp
// a render can afford), whose division is several times faster than a 64-bit one (it runs twice
// per sample); 64-bit beyond.
class StratumPermutation {
 public:
  StratumPermutation(PixelSampler& sampler, int n) : n_(static_cast<std::uint64_t>(n)) {
    std::int64_t a =
        2 * static_cast<std::int64_t>(sampler.NextBits() % static_cast<std::uint64_t>(n)) + 1;
    while (std::gcd(a, static_cast<std::int64_t>(n)) != 1) a += 2;
    a_ = static_cast<std::uint64_t>(a % n);  // the same permutation: a s ≡ (a mod n) s
    b_ = sampler.NextBits() % static_cast<std::uint64_t>(n);
  }
  int operator()(int s) const {
    if (n_ < (1u << 16)) {
      return static_cast<int>((static_cast<std::uint32_t>(a_) * static_cast<std::uint32_t>(s) +
                               static_cast<std::uint32_t>(b_)) %
                              static_cast<std::uint32_t>(n_));
    }
    return static_cast<int>((a_ * static_cast<std::uint64_t>(s) + b_) % n_);
  }

 private:
  std::uint64_t n_;
  std::uint64_t a_ = 1;
  std::uint64_t b_ = 0;
};

// Division by a positive integer n that is a multiplication when n is a power of two: its
// reciprocal is then exact, and so x · (1 / n) rounds exactly as x / n (the default 16 spp and
// 4 × 4 strata divide a few times per sample).
class DivideBy {
 public:
  explicit DivideBy(int n)
      : n_(static_cast<float>(n)),
        inverse_(1.0f / static_cast<float>(n)),
        power_of_two_(n > 0 && (n & (n - 1)) == 0) {}
  float operator()(float x) const { return power_of_two_ ? x * inverse_ : x / n_; }

 private:
  float n_;
  float inverse_;
  bool power_of_two_;
};

// x clamped below 1 (float rounding of (k + u) / n can reach 1).
float Below1(float x) { return std::min(x, 0x1.fffffep-1f); }

// Flush denormals to zero in this thread, as Embree recommends for speed; set in every task so
// that every worker thread computes alike.
void SetFlushToZero() {
#if defined(__SSE3__)
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
}

}  // namespace

void RenderInput::Check() const {
  for (size_t i = 0; i < objects.size(); ++i) {
    const std::string at = "RenderInput.objects[" + std::to_string(i) + "]";
    if (objects[i].mesh < 0 || objects[i].mesh >= static_cast<int>(meshes.size()))
      throw std::invalid_argument(at + ".mesh is out of range");
    try {
      objects[i].material.Check();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(at + ": " + e.what());
    }
    if (!objects[i].world_from_object.matrix().allFinite())
      throw std::invalid_argument(at + ".world_from_object is not finite");
  }
  if (render.samples_per_pixel < 1)
    throw std::invalid_argument("RenderInput.render.samples_per_pixel must be >= 1");
  if (render.max_depth < 0)
    throw std::invalid_argument("RenderInput.render.max_depth must be >= 0");
}

void RendererOptions::Check() const {
  camera_rays.Check();
  if (tile_size_px < 1) throw std::invalid_argument("RendererOptions.tile_size_px must be >= 1");
}

cad::TriangleMesh PalletMesh(const scenes::Pallet& pallet) {
  cad::ExtrusionOptions options;
  options.outer = Rectangle(pallet.size_mm);
  options.height_mm = pallet.thickness_mm;
  return ShiftedZ(cad::Extrude(options).mesh, -pallet.thickness_mm);
}

cad::TriangleMesh ClutterMesh(const scenes::ClutterItem& item) {
  cad::ExtrusionOptions options;
  if (item.shape == scenes::ClutterShape::kBox) {
    options.outer = Rectangle(item.size_mm.head<2>());
  } else {
    options.outer.radius_mm = 0.5 * item.size_mm.x();
  }
  options.height_mm = item.size_mm.z();
  return ShiftedZ(cad::Extrude(options).mesh, -0.5 * item.size_mm.z());
}

RenderInput BuildRenderInput(const scenes::Scene& scene, const std::vector<PlacedMesh>& parts) {
  RenderInput input;
  input.lights = scene.lights;
  input.sensor = scene.sensor;
  input.render = scene.render;
  input.meshes.push_back(PalletMesh(scene.pallet));
  input.objects.push_back({0,
                           Eigen::Isometry3d::Identity(),
                           scenes::ResolveMaterial(scene.pallet.material, scene.materials),
                           0});
  std::map<const cad::TriangleMesh*, int> mesh_index;
  int next_id = 1;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].mesh == nullptr)
      throw std::invalid_argument("BuildRenderInput: parts[" + std::to_string(i) +
                                  "].mesh is null");
    auto [it, inserted] = mesh_index.emplace(parts[i].mesh, static_cast<int>(input.meshes.size()));
    if (inserted) input.meshes.push_back(*parts[i].mesh);
    input.objects.push_back({it->second, parts[i].world_from_part, parts[i].material, next_id++});
  }
  for (const scenes::ClutterItem& item : scene.clutter) {
    input.meshes.push_back(ClutterMesh(item));
    input.objects.push_back({static_cast<int>(input.meshes.size()) - 1,
                             item.world_from_item,
                             scenes::ResolveMaterial(item.material, scene.materials),
                             next_id++});
  }
  for (const scenes::PrintedSheet& sheet : scene.printed_sheets) {
    input.meshes.push_back(PrintedSheetMesh(sheet));
    auto pattern = std::make_shared<PrintedPattern>();
    pattern->ink = scenes::ResolveMaterial(sheet.ink_material, scene.materials);
    pattern->thickness_mm = sheet.thickness_mm;
    pattern->circles = sheet.circles;
    input.objects.push_back({static_cast<int>(input.meshes.size()) - 1,
                             scenes::WorldFromSheet(sheet),
                             scenes::ResolveMaterial(sheet.paper_material, scene.materials),
                             next_id++,
                             pattern});
  }
  return input;
}

struct Renderer::Impl {
  RenderInput input;
  RendererOptions options;
  EmbreeScene scene;
  std::vector<ShadingObject> shading;  // per Embree instance
  std::vector<int> instance_object;    // Embree instance → objects index
  std::unique_ptr<LightSet> lights;
  std::unique_ptr<PathTracer> tracer;
};

Renderer::Renderer(const RenderInput& input, const RendererOptions& options)
    : impl_(std::make_unique<Impl>()) {
  input.Check();
  options.Check();
  impl_->input = input;
  impl_->options = options;
  std::vector<int> embree_mesh(input.meshes.size(), -1);
  std::vector<std::shared_ptr<const std::vector<Eigen::Vector3f>>> mesh_tangents(
      input.meshes.size());
  std::vector<std::shared_ptr<const std::vector<CornerNormals>>> mesh_normals(input.meshes.size());
  for (size_t i = 0; i < input.objects.size(); ++i) {
    const RenderObject& object = input.objects[i];
    if (embree_mesh[object.mesh] < 0) {
      embree_mesh[object.mesh] = impl_->scene.AddMesh(input.meshes[object.mesh]);
      mesh_tangents[object.mesh] = std::make_shared<const std::vector<Eigen::Vector3f>>(
          ShadingTangentsOfMesh(input.meshes[object.mesh]));
      if (input.render.smooth_shading) {
        mesh_normals[object.mesh] = std::make_shared<const std::vector<CornerNormals>>(
            SmoothCornerNormals(input.meshes[object.mesh]));
      }
    }
    const int instance =
        impl_->scene.AddInstance(embree_mesh[object.mesh], object.world_from_object);
    if (instance >= static_cast<int>(impl_->instance_object.size())) {
      impl_->instance_object.resize(instance + 1, -1);
      impl_->shading.resize(instance + 1, ShadingObject{Bsdf(scenes::Material{})});
    }
    impl_->instance_object[instance] = static_cast<int>(i);
    impl_->shading[instance] =
        ShadingObject{Bsdf(object.material),
                      (object.world_from_object.linear() * Eigen::Vector3d::UnitX()).cast<float>()};
    impl_->shading[instance].tangents_object = mesh_tangents[object.mesh];
    impl_->shading[instance].normals_object = mesh_normals[object.mesh];
    impl_->shading[instance].world_from_object = object.world_from_object.linear().cast<float>();
    if (object.material.grain == scenes::Grain::kAroundZ) {
      impl_->shading[instance].grain_axis_world =
          (object.world_from_object.linear() * Eigen::Vector3d::UnitZ()).cast<float>();
      impl_->shading[instance].grain_axis_origin_world = object.world_from_object.translation();
    }
    if (object.pattern) {
      impl_->shading[instance].pattern =
          MakePatternShading(*object.pattern, object.world_from_object);
    }
  }
  impl_->scene.Commit();
  impl_->lights = std::make_unique<LightSet>(input.lights);
  PathTracerOptions tracer_options;
  tracer_options.max_depth = input.render.max_depth;
  tracer_options.roulette_start_depth = input.render.roulette_start_depth;
  tracer_options.regularise_roughness = static_cast<float>(input.render.regularise_roughness);
  tracer_options.indirect_clamp = static_cast<float>(input.render.indirect_clamp);
  tracer_options.straight_through_glass = input.render.straight_through_glass;
  impl_->tracer =
      std::make_unique<PathTracer>(impl_->scene, impl_->shading, *impl_->lights, tracer_options);
}

Renderer::~Renderer() = default;

RenderedImage Renderer::Render(const scenes::PinholeCamera& camera, int camera_index) const {
  const auto start = std::chrono::steady_clock::now();
  const CameraRays rays(camera, impl_->options.camera_rays);
  const RenderInput& input = impl_->input;
  const int width = camera.width_px;
  const int height = camera.height_px;
  const int spp = input.render.samples_per_pixel;
  const int max_spp = input.render.adaptive_max_samples_per_pixel;
  const bool adaptive = max_spp > spp;
  // Stratify the pixel area on a k × k grid when spp is a square, else plain random positions.
  const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(spp))));
  // Column and row of each stratum index s in the side × side grid, so that the loops below
  // look them up instead of dividing twice per use.
  std::vector<std::array<int, 2>> cell_of(static_cast<size_t>(spp));
  for (int s = 0; s < spp; ++s) cell_of[s] = {s % side, s / side};
  const DivideBy by_spp(spp);
  const Eigen::Isometry3d cam_from_world = scenes::CamFromWorld(camera);

  RenderedImage image;
  image.width = width;
  image.height = height;
  image.radiance_rgb.assign(static_cast<size_t>(width) * height * 3, 0.0f);
  image.depth_mm.assign(static_cast<size_t>(width) * height, 0.0f);
  image.instance_id.assign(static_cast<size_t>(width) * height, -1);
  // Adaptive sampling: the first pass's per-pixel sums of grey value and of its square.
  std::vector<double> grey_sum, grey_sum_sq;
  if (adaptive) {
    grey_sum.assign(static_cast<size_t>(width) * height, 0.0);
    grey_sum_sq.assign(static_cast<size_t>(width) * height, 0.0);
  }

  const int tile = impl_->options.tile_size_px;
  const int tiles_x = (width + tile - 1) / tile;
  const int tiles_y = (height + tile - 1) / tile;
  std::vector<PathStats> tile_stats(static_cast<size_t>(tiles_x) * tiles_y);
  std::vector<std::int64_t> tile_camera_rays(tile_stats.size(), 0);
  std::vector<std::int64_t> tile_truth_rays(tile_stats.size(), 0);

  // The strata of a set of a pixel's samples: the first spp, and the adaptive pass's further
  // ones, are each stratified on their own (so that either is as good as a render of that many
  // samples). For the first set the cells come from cell_of, for the other by division.
  struct SampleStrata {
    int count;  // samples of the set
    int side;   // the pixel area and the first BSDF sample on side × side cells, if square
    bool square;
    DivideBy by_count;
    DivideBy by_side;
    explicit SampleStrata(int n)
        : count(n),
          side(static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))))),
          square(side * side == n),
          by_count(n),
          by_side(side) {}
  };
  const SampleStrata first_strata(spp);
  // Samples [first_sample, first_sample + strata.count) of pixel (x, y), added to `sum` (and
  // their grey values to the adaptive sums).
  const auto trace_samples = [&](int x,
                                 int y,
                                 int first_sample,
                                 const SampleStrata& strata,
                                 Rgb& sum,
                                 double& sum_grey,
                                 double& sum_grey_sq,
                                 PathStats& stats,
                                 std::int64_t& camera_rays) {
    const std::int64_t pixel = static_cast<std::int64_t>(y) * width + x;
    const int end_sample = first_sample + strata.count;
    const bool table = first_sample == 0;  // cell_of holds the first set's cells
    const auto cell = [&](int k) {
      return table ? cell_of[k] : std::array<int, 2>{k % strata.side, k / strata.side};
    };
    // The first vertex's light choice is stratified over the set's samples: its k-th sample
    // takes stratum (a k + b) mod count, a permutation (a coprime to count) drawn per pixel and
    // set, so that it does not follow the pixel-area strata. The light choice matters most:
    // without its strata, the further samples of a metal block's top face lit by two tubes were
    // 4 times as noisy per sample as the first ones.
    // Likewise the first BSDF sample's direction over the side × side grid (square counts).
    PixelSampler strata_sampler(
        input.render.seed, camera_index, pixel, first_sample, RandomPurpose::kStratification);
    const StratumPermutation light_strata(strata_sampler, strata.count);
    const StratumPermutation bsdf_strata(strata_sampler, strata.count);
    // The camera rays of a batch. Only their origins and directions are written per sample:
    // t_near and t_far stay as Ray initialises them, as for every camera ray (GCC builds that
    // pair on the stack with two 8-byte stores and copies it as one 16-byte word, which cannot
    // be store-forwarded: a stall per camera ray).
    std::array<Ray, kCameraRayBatch> batch_rays;
    // The pixel's camera rays are traced together in batches (coherent: they share most of the
    // traversal), then each path continues on its own. The batching depends only on the sample
    // set, so the image does not depend on threads or tiles.
    // The pixel's part of the samples' stream keys, hashed once per pixel.
    const std::uint64_t pixel_key =
        PixelStreamKey(input.render.seed, camera_index, pixel, RandomPurpose::kPathTracing);
    for (int first = first_sample; first < end_sample; first += kCameraRayBatch) {
      const int end = std::min(end_sample, first + kCameraRayBatch);
      std::array<int, kCameraRayBatch> batch_sample;
      std::array<std::optional<RayHit>, kCameraRayBatch> batch_hits;
      int n = 0;
      for (int s = first; s < end; ++s) {
        PixelSampler sampler(pixel_key, s);
        const float u = sampler.Next1D();
        const float v = sampler.Next1D();
        // The k-th sample of the set jitters within cell (column, row) of the side x side grid.
        Eigen::Vector2d offset(u, v);
        if (strata.square) {
          const auto [column, row] = cell(s - first_sample);
          offset = Eigen::Vector2d(strata.by_side(column + u), strata.by_side(row + v));
        }
        const auto ray =
            rays.RayThrough(Eigen::Vector2d(x - 0.5 + offset.x(), y - 0.5 + offset.y()));
        if (!ray) continue;
        batch_rays[n].origin_mm = ray->origin_mm;
        batch_rays[n].direction = ray->direction;
        batch_sample[n] = s;
        ++n;
      }
      impl_->scene.IntersectCoherent(std::span<const Ray>(batch_rays.data(), n),
                                     std::span<std::optional<RayHit>>(batch_hits.data(), n),
                                     /*refine_t=*/false);
      for (int i = 0; i < n; ++i) {
        const int s = batch_sample[i];
        const int k = s - first_sample;
        // The sample's stream again, past the two numbers of its pixel position.
        PixelSampler sampler(pixel_key, s);
        sampler.Next1D();
        sampler.Next1D();
        FirstVertexNumbers numbers;
        numbers.light = Below1(strata.by_count(light_strata(k) + sampler.Next1D()));
        const float bu = sampler.Next1D(), bv = sampler.Next1D();
        if (strata.square) {
          // Column and row of the cell in the side × side grid.
          const auto [column, row] = cell(bsdf_strata(k));
          numbers.bsdf = Eigen::Vector2f(Below1(strata.by_side(static_cast<float>(column) + bu)),
                                         Below1(strata.by_side(static_cast<float>(row) + bv)));
        }
        ++camera_rays;
        const Rgb radiance =
            impl_->tracer->Radiance(batch_rays[i], batch_hits[i], sampler, stats, numbers);
        sum += radiance;
        if (adaptive) {
          const double grey = Luminance(radiance[0], radiance[1], radiance[2]);
          sum_grey += grey;
          sum_grey_sq += grey * grey;
        }
      }
    }
  };

  // Calls visit(x, y, pixel index) for every pixel of tile t, row by row.
  const auto for_each_pixel_of_tile = [&](int t, const auto& visit) {
    const int x0 = (t % tiles_x) * tile;
    const int y0 = (t / tiles_x) * tile;
    for (int y = y0; y < std::min(y0 + tile, height); ++y) {
      for (int x = x0; x < std::min(x0 + tile, width); ++x) {
        visit(x, y, static_cast<std::int64_t>(y) * width + x);
      }
    }
  };

  // First pass: spp samples in every pixel, and the ground truth.
  std::vector<Rgb> pixel_sum(static_cast<size_t>(width) * height, Rgb::Zero());
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const auto& range) {
    SetFlushToZero();
    for (int t = range.begin(); t != range.end(); ++t) {
      // Counted locally and stored once per tile: neighbouring tiles' counters share cache lines.
      PathStats stats;
      std::int64_t camera_rays = 0;
      std::int64_t truth_rays = 0;
      for_each_pixel_of_tile(t, [&](int x, int y, std::int64_t pixel) {
        // Ground truth through the pixel centre.
        if (const auto centre_ray = rays.RayThrough(Eigen::Vector2d(x, y))) {
          ++stats.scene_rays;
          ++truth_rays;
          if (const auto hit = impl_->scene.Intersect(*centre_ray)) {
            const Eigen::Vector3d point = centre_ray->origin_mm + hit->t * centre_ray->direction;
            image.depth_mm[pixel] = static_cast<float>((cam_from_world * point).z());
            image.instance_id[pixel] =
                input.objects[impl_->instance_object[hit->instance]].instance_id;
          }
        }
        double sum_grey = 0.0, sum_grey_sq = 0.0;
        trace_samples(
            x, y, 0, first_strata, pixel_sum[pixel], sum_grey, sum_grey_sq, stats, camera_rays);
        if (adaptive) {
          grey_sum[pixel] = sum_grey;
          grey_sum_sq[pixel] = sum_grey_sq;
        }
      });
      tile_stats[t] = stats;
      tile_camera_rays[t] = camera_rays;
      tile_truth_rays[t] = truth_rays;
    }
  });

  std::vector<int> pixel_samples(static_cast<size_t>(width) * height, spp);
  if (adaptive) {
    pixel_samples =
        AdaptiveSampleCounts(input.render, input.sensor, width, height, grey_sum, grey_sum_sq);
    // Second pass: the further samples, in the same tiles (their grey sums are not needed).
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const auto& range) {
      SetFlushToZero();
      for (int t = range.begin(); t != range.end(); ++t) {
        PathStats stats;
        std::int64_t camera_rays = 0;
        for_each_pixel_of_tile(t, [&](int x, int y, std::int64_t pixel) {
          if (pixel_samples[pixel] <= spp) return;
          double unused_sum = 0.0, unused_sum_sq = 0.0;
          trace_samples(x,
                        y,
                        spp,
                        SampleStrata(pixel_samples[pixel] - spp),
                        pixel_sum[pixel],
                        unused_sum,
                        unused_sum_sq,
                        stats,
                        camera_rays);
        });
        tile_stats[t].scene_rays += stats.scene_rays;
        tile_stats[t].shadow_rays += stats.shadow_rays;
        tile_camera_rays[t] += camera_rays;
      }
    });
  }
  for (size_t pixel = 0; pixel < pixel_sum.size(); ++pixel) {
    const int n = pixel_samples[pixel];
    for (int c = 0; c < 3; ++c) {
      image.radiance_rgb[pixel * 3 + c] =
          n == spp ? by_spp(pixel_sum[pixel][c]) : pixel_sum[pixel][c] / static_cast<float>(n);
    }
  }

  for (size_t t = 0; t < tile_stats.size(); ++t) {
    image.stats.camera_rays += tile_camera_rays[t];
    image.stats.scene_rays += tile_stats[t].scene_rays;
    image.stats.shadow_rays += tile_stats[t].shadow_rays;
    image.stats.ground_truth_rays += tile_truth_rays[t];
  }
  image.channels = input.sensor.rgb ? 3 : 1;
  image.pixels =
      ApplySensor(input.sensor, width, height, image.radiance_rgb, input.render.seed, camera_index);
  image.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return image;
}

std::vector<int> AdaptiveSampleCounts(const scenes::RenderSettings& render,
                                      const scenes::Sensor& sensor,
                                      int width,
                                      int height,
                                      const std::vector<double>& grey_sum,
                                      const std::vector<double>& grey_sum_sq) {
  const int spp = render.samples_per_pixel;
  const size_t count = static_cast<size_t>(width) * height;
  if (grey_sum.size() != count || grey_sum_sq.size() != count)
    throw std::invalid_argument("AdaptiveSampleCounts: sums of the wrong size");
  // Grey levels per unit of radiance: the sensor's digital value is gain × exposure × radiance ×
  // (2^bits − 1), stored rescaled to 8 bits (sim/sensor.h); vignetting ignored (it only darkens).
  const double grey_per_radiance = sensor.gain * sensor.exposure * 255.0;
  // Each pixel's per-sample variance of its grey level (grey levels²), estimated from its first
  // samples.
  std::vector<double> variance(count, 0.0);
  if (spp > 1) {
    for (size_t pixel = 0; pixel < count; ++pixel) {
      const double mean = grey_sum[pixel] / spp;
      variance[pixel] = std::max(0.0, (grey_sum_sq[pixel] - spp * mean * mean) / (spp - 1)) *
                        grey_per_radiance * grey_per_radiance;
    }
  }
  // The variance averaged over the 3 × 3 neighbourhood: from 16 samples of a heavy-tailed
  // distribution one pixel's estimate is itself noisy, and a count decided by the pixel's own
  // samples alone would favour (bias the pixel towards) the samples that made it ask.
  // n samples bring the standard error σ / √n to the target: n = σ² / target², rounded up to a
  // multiple of spp (a few count levels; the further samples are stratified as one set).
  const double target2 = render.adaptive_noise_grey * render.adaptive_noise_grey;
  std::vector<int> counts(count, spp);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double sum = 0.0;
      int n = 0;
      for (int yy = std::max(0, y - 1); yy <= std::min(height - 1, y + 1); ++yy) {
        for (int xx = std::max(0, x - 1); xx <= std::min(width - 1, x + 1); ++xx) {
          sum += variance[static_cast<size_t>(yy) * width + xx];
          ++n;
        }
      }
      const double wanted = spp * std::ceil(sum / n / target2 / spp);
      counts[static_cast<size_t>(y) * width + x] = static_cast<int>(
          std::clamp(wanted,
                     static_cast<double>(spp),
                     static_cast<double>(std::max(spp, render.adaptive_max_samples_per_pixel))));
    }
  }
  return counts;
}

RenderedImage RenderImage(const RenderInput& input,
                          const scenes::PinholeCamera& camera,
                          int camera_index) {
  return Renderer(input).Render(camera, camera_index);
}

std::ostream& operator<<(std::ostream& os, const RenderStats& stats) {
  return os << "RenderStats{" << stats.camera_rays << " camera rays, " << stats.scene_rays
            << " scene rays, " << stats.shadow_rays << " shadow rays, " << stats.ground_truth_rays
            << " ground-truth rays, " << stats.seconds << " s}";
}

}  // namespace palletlab::sim
