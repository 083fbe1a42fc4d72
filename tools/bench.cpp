// `palletlab bench render`: the speed benchmark of the simulator (issue 5 "Speed"). Renders one
// frame of the built-in thesis-protocol dataset (512 × 512 stereo pair, the spec's quality) and
// prints seconds per pair, the renderer's rays per second (camera, bounce and shadow rays as the
// path tracer counts them), the rate of bare Embree traversal of as many rays on the same scene
// (sim/traversal_benchmark.h), their ratio, the time of a whole frame with its ground truth and
// the projected time of a dataset; then the image noise at that quality: RMS difference, in grey
// levels, to a high-spp reference on a crop around the first part, with the sensor's noise off,
// next to the RMS noise the sensor itself adds, the count of fireflies and the mean grey level
// against the unbiased (unregularised, unclamped) reference.
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenes/dataset_spec.h"
#include "scenes/material.h"
#include "scenes/scene_generators.h"
#include "scenes/scene_geometry.h"
#include "sim/dataset_generation.h"
#include "sim/renderer.h"
#include "sim/sensor.h"
#include "sim/traversal_benchmark.h"
#include "tools/command.h"
#include "tools/number_checks.h"

namespace palletlab::tools {
namespace {

struct BenchRenderOptions {
  std::string spec = "thesis_protocol";  // built-in dataset spec
  int frame = 0;                         // frame of the spec
  int samples_per_pixel = 0;             // 0 = as the spec says
  double regularise_roughness = -1.0;    // render.regularise_roughness; < 0 = as the spec says
  double indirect_clamp = -1.0;          // render.indirect_clamp; < 0 = as the spec says
  std::string straight_through_glass = "spec";  // render.straight_through_glass: spec, on, off
  std::string smooth_shading = "spec";          // render.smooth_shading: spec, on, off
  int adaptive_max_spp = -1;          // render.adaptive_max_samples_per_pixel; < 0 = as the spec
  double adaptive_noise_grey = -1.0;  // render.adaptive_noise_grey; <= 0 = as the spec says
  int threads = 0;                    // 0 = all cores
  int reference_spp = 256;            // of the noise reference; 0 = no noise measurement
  int crop_px = 128;                  // side of the noise crop
  int dataset_pairs = 200;            // of the projection
  int cores = 2;                      // of the projection
  std::string images_dir;             // when set: left.png and the noise crops are written
};

// Wall-clock and process CPU time of a piece of work.
struct Timer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  std::clock_t cpu = std::clock();
  double WallSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
  }
  double CpuSeconds() const { return static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC; }
};

// A crop_px × crop_px window of `camera` around `centre_px` (clipped to the image): the same
// rays as the full camera's pixels there, because distortion acts on normalised coordinates.
scenes::PinholeCamera Crop(const scenes::PinholeCamera& camera,
                           const Eigen::Vector2d& centre_px,
                           int crop_px) {
  scenes::PinholeCamera crop = camera;
  crop.width_px = std::min(crop_px, camera.width_px);
  crop.height_px = std::min(crop_px, camera.height_px);
  const int x0 = std::clamp(static_cast<int>(std::lround(centre_px.x())) - crop.width_px / 2,
                            0,
                            camera.width_px - crop.width_px);
  const int y0 = std::clamp(static_cast<int>(std::lround(centre_px.y())) - crop.height_px / 2,
                            0,
                            camera.height_px - crop.height_px);
  crop.intrinsics.cx -= x0;
  crop.intrinsics.cy -= y0;
  return crop;
}

double Rms(const std::vector<std::uint8_t>& a,
           const std::vector<std::uint8_t>& b,
           const std::vector<std::int32_t>& instance_id,
           bool parts_only) {
  double sum = 0.0;
  std::int64_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (parts_only && instance_id[i] < 1) continue;
    const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
    sum += d * d;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

void Run(const BenchRenderOptions& options) {
  std::unique_ptr<tbb::global_control> limit;
  if (options.threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<size_t>(options.threads));
  }
  const int threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  const scenes::DatasetSpec spec = scenes::BuiltInDatasetSpec(options.spec);
  const scenes::GeneratedFrame generated = scenes::GenerateFrame(spec, options.frame);
  scenes::Scene scene = generated.scene;
  if (options.samples_per_pixel > 0) scene.render.samples_per_pixel = options.samples_per_pixel;
  if (options.regularise_roughness >= 0.0)
    scene.render.regularise_roughness = options.regularise_roughness;
  if (options.indirect_clamp >= 0.0) scene.render.indirect_clamp = options.indirect_clamp;
  if (options.straight_through_glass != "spec")
    scene.render.straight_through_glass = options.straight_through_glass == "on";
  if (options.smooth_shading != "spec")
    scene.render.smooth_shading = options.smooth_shading == "on";
  if (options.adaptive_max_spp >= 0)
    scene.render.adaptive_max_samples_per_pixel = options.adaptive_max_spp;
  if (options.adaptive_noise_grey > 0.0)
    scene.render.adaptive_noise_grey = options.adaptive_noise_grey;
  const scenes::ResolvedScene resolved = scenes::ResolveScene(scenes::ResolveOptions{}, scene);
  std::vector<sim::PlacedMesh> placed;
  for (const scenes::ResolvedPart& part : resolved.parts) {
    placed.push_back({&part.part->mesh,
                      part.world_from_part,
                      scenes::ResolveMaterial(part.material, scene.materials)});
  }
  const sim::RenderInput input = sim::BuildRenderInput(scene, placed);
  const int spp = input.render.samples_per_pixel;
  std::cout << fmt::format(
      "palletlab bench render: {} frame {} ({} parts), {} × {} stereo pair, {} spp, max depth {}, "
      "regularise roughness {}, indirect clamp {}, straight-through glass {}, smooth shading {}, "
      "adaptive sampling {}, {} threads\n",
      options.spec,
      options.frame,
      resolved.parts.size(),
      scene.rig.left.width_px,
      scene.rig.left.height_px,
      spp,
      input.render.max_depth,
      input.render.regularise_roughness,
      input.render.indirect_clamp,
      input.render.straight_through_glass ? "on" : "off",
      input.render.smooth_shading ? "on" : "off",
      input.render.adaptive_max_samples_per_pixel > spp
          ? fmt::format("up to {} spp where the noise exceeds {} grey levels",
                        input.render.adaptive_max_samples_per_pixel,
                        input.render.adaptive_noise_grey)
          : std::string("off"),
      threads);

  // The renderer: both cameras of the pair.
  const sim::Renderer renderer(input);
  const Timer render_timer;
  const sim::RenderedImage left = renderer.Render(scene.rig.left, 0);
  const sim::RenderedImage right = renderer.Render(scene.rig.right, 1);
  const double render_wall_s = render_timer.WallSeconds();
  const double render_cpu_s = render_timer.CpuSeconds();
  sim::RenderStats stats = left.stats;
  stats.camera_rays += right.stats.camera_rays;
  stats.scene_rays += right.stats.scene_rays;
  stats.shadow_rays += right.stats.shadow_rays;
  stats.ground_truth_rays += right.stats.ground_truth_rays;
  const std::int64_t bounce_rays = stats.scene_rays - stats.camera_rays - stats.ground_truth_rays;
  const std::int64_t traced = stats.camera_rays + bounce_rays + stats.shadow_rays;
  // Rates per CPU-second (all threads summed): other processes on the cores change the wall
  // time, not the CPU time, so renderer and bare traversal compare fairly in a shared machine.
  const double render_rate = static_cast<double>(traced) / render_cpu_s;

  // The ceiling: as many rays through bare Embree traversal.
  sim::TraversalWorkload workload;
  workload.camera_rays = stats.camera_rays;
  workload.bounce_rays = bounce_rays;
  workload.shadow_rays = stats.shadow_rays;
  workload.samples_per_pixel = spp;
  workload.seed = input.render.seed;
  const sim::TraversalTiming bare = sim::TimeBareTraversal(input, scene.rig.left, workload);
  const double bare_rate = bare.RaysPerCpuSecond();

  // A whole frame as the dataset generator makes it: both renders plus the ground truth.
  const Timer frame_timer;
  const scenes::FrameTruth frame = sim::RenderFrameTruth(0, scene, resolved);
  const double frame_wall_s = frame_timer.WallSeconds();
  const double frame_cpu_s = frame_timer.CpuSeconds();
  (void)frame;

  std::cout << fmt::format(
      "renderer:   {:.2f} s per pair (wall; {:.2f} CPU-s), {:.3g} rays per CPU-s ({:.3g} per "
      "wall-s): "
      "{} camera + {} bounce + {} shadow rays ({:.2f} rays per sample, {:.1f} samples per pixel; "
      "{} "
      "ground-truth rays not counted)\n",
      render_wall_s,
      render_cpu_s,
      render_rate,
      static_cast<double>(traced) / render_wall_s,
      stats.camera_rays,
      bounce_rays,
      stats.shadow_rays,
      static_cast<double>(traced) /
          static_cast<double>(std::max<std::int64_t>(1, stats.camera_rays)),
      static_cast<double>(stats.camera_rays) /
          (2.0 * scene.rig.left.width_px * scene.rig.left.height_px),
      stats.ground_truth_rays);
  std::cout << fmt::format(
      "bare Embree: {:.3g} rays per CPU-s ({:.3g} per wall-s) for the same counts (rtcIntersect1M "
      "coherent camera {:.2f} s, rtcIntersect1 bounce {:.2f} s; rtcOccluded1 shadow {:.2f} s, "
      "wall; synthetic rays: "
      "jittered camera rays, cosine bounces and light samples from the camera rays' hits)\n",
      bare_rate,
      bare.RaysPerSecond(),
      bare.camera_seconds,
      bare.bounce_seconds,
      bare.shadow_seconds);
  std::cout << fmt::format("ratio:      renderer / bare traversal = {:.2f} (target >= 0.5)\n",
                           bare_rate > 0.0 ? render_rate / bare_rate : 0.0);
  const double per_pair_two_cores_s = frame_cpu_s / options.cores;
  std::cout << fmt::format(
      "frame:      {:.2f} s wall, {:.2f} CPU-s with ground truth and features; projected {} pairs "
      "on {} cores: {:.1f} min (CPU-s / cores; {:.1f} min at this run's wall time)\n",
      frame_wall_s,
      frame_cpu_s,
      options.dataset_pairs,
      options.cores,
      options.dataset_pairs * per_pair_two_cores_s / 60.0,
      options.dataset_pairs * frame_wall_s / 60.0);

  if (options.reference_spp <= 0 || resolved.parts.empty()) return;
  // Noise: the crop around the first part, sensor noise off, against a high-spp reference.
  const auto centre =
      scenes::Project(scene.rig.left, resolved.parts.front().world_from_part.translation());
  const scenes::PinholeCamera crop =
      Crop(scene.rig.left,
           centre.value_or(
               Eigen::Vector2d(scene.rig.left.width_px / 2.0, scene.rig.left.height_px / 2.0)),
           options.crop_px);
  sim::RenderInput quiet = input;
  quiet.sensor.shot_noise = false;
  quiet.sensor.read_noise_electrons = 0.0;
  const sim::RenderedImage test = sim::Renderer(quiet).Render(crop, 0);
  // The reference is unbiased: no path regularisation, no clamp, so that the noise figure
  // includes their bias and the mean grey levels below show it. Straight-through glass stays as
  // the test render has it: it is the light transport the image models, not noise reduction.
  sim::RenderInput reference_input = quiet;
  reference_input.render.samples_per_pixel = options.reference_spp;
  reference_input.render.regularise_roughness = 0.0;
  reference_input.render.indirect_clamp = 0.0;
  reference_input.render.adaptive_max_samples_per_pixel = 0;
  const Timer reference_timer;
  const sim::RenderedImage reference = sim::Renderer(reference_input).Render(crop, 0);
  const double reference_s = reference_timer.WallSeconds();
  // The sensor's own noise on the reference radiance, for scale.
  const std::vector<std::uint8_t> noisy = sim::ApplySensor(input.sensor,
                                                           reference.width,
                                                           reference.height,
                                                           reference.radiance_rgb,
                                                           input.render.seed,
                                                           0);
  std::cout << fmt::format(
      "noise:      {} spp{} vs {} spp ({:.1f} s) on a {} × {} crop around part 1, sensor noise "
      "off: "
      "RMS {:.2f} grey levels over the crop, {:.2f} over the part's pixels; the sensor's own "
      "noise: RMS {:.2f} over the crop, {:.2f} over the part\n",
      spp,
      input.render.adaptive_max_samples_per_pixel > spp
          ? fmt::format(" (adaptive: {:.1f} on average)",
                        static_cast<double>(test.stats.camera_rays) /
                            (static_cast<double>(crop.width_px) * crop.height_px))
          : std::string(),
      options.reference_spp,
      reference_s,
      crop.width_px,
      crop.height_px,
      Rms(test.pixels, reference.pixels, reference.instance_id, false),
      Rms(test.pixels, reference.pixels, reference.instance_id, true),
      Rms(noisy, reference.pixels, reference.instance_id, false),
      Rms(noisy, reference.pixels, reference.instance_id, true));
  // Fireflies: pixels much brighter than the reference; bias: the crop's mean grey level.
  int fireflies = 0;
  double mean_test = 0.0, mean_reference = 0.0;
  for (size_t i = 0; i < test.pixels.size(); ++i) {
    fireflies += static_cast<int>(test.pixels[i]) > static_cast<int>(reference.pixels[i]) + 32;
    mean_test += test.pixels[i];
    mean_reference += reference.pixels[i];
  }
  mean_test /= static_cast<double>(std::max<size_t>(1, test.pixels.size()));
  mean_reference /= static_cast<double>(std::max<size_t>(1, reference.pixels.size()));
  std::cout << fmt::format(
      "fireflies:  {} crop pixels more than 32 grey levels above the reference; mean grey {:.2f} "
      "vs {:.2f} in the unbiased reference ({:+.2f} %)\n",
      fireflies,
      mean_test,
      mean_reference,
      mean_reference > 0.0 ? 100.0 * (mean_test / mean_reference - 1.0) : 0.0);
  if (!options.images_dir.empty()) {
    std::filesystem::create_directories(options.images_dir);
    const auto write = [&](const std::string& name, const sim::RenderedImage& image) {
      const cv::Mat mat(image.height,
                        image.width,
                        image.channels == 1 ? CV_8UC1 : CV_8UC3,
                        const_cast<std::uint8_t*>(image.pixels.data()));
      const std::string file = (std::filesystem::path(options.images_dir) / name).string();
      if (!cv::imwrite(file, mat)) throw std::runtime_error(file + ": cannot write");
    };
    write("left.png", left);
    write(fmt::format("crop_{}spp.png", spp), test);
    write(fmt::format("crop_{}spp.png", options.reference_spp), reference);
  }
}

}  // namespace

Command AddBenchCommand(CLI::App& parent) {
  auto options = std::make_shared<BenchRenderOptions>();
  CLI::App* app = parent.add_subcommand("bench", "Benchmarks (not tests): timings and rates");
  app->require_subcommand(1);
  CLI::App* render = app->add_subcommand(
      "render",
      "Render one frame of a built-in dataset spec: seconds per stereo pair, renderer vs bare "
      "Embree rays per second, projected dataset time, and noise against a high-spp reference");
  render->add_option("--spec", options->spec, "Built-in dataset spec")->capture_default_str();
  render->add_option("--frame", options->frame, "Frame of the spec")
      ->check(NonNegative())
      ->capture_default_str();
  render->add_option("--spp", options->samples_per_pixel, "Samples per pixel; 0 = as the spec says")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  render
      ->add_option("--regularise-roughness",
                   options->regularise_roughness,
                   "render.regularise_roughness of the scene; < 0 = as the spec says")
      ->capture_default_str();
  render
      ->add_option("--indirect-clamp",
                   options->indirect_clamp,
                   "render.indirect_clamp of the scene; < 0 = as the spec says")
      ->capture_default_str();
  render
      ->add_option(
          "--straight-through-glass",
          options->straight_through_glass,
          "render.straight_through_glass of the scene: on, off, or spec (as the spec says)")
      ->check(CLI::IsMember({"spec", "on", "off"}))
      ->capture_default_str();
  render
      ->add_option("--smooth-shading",
                   options->smooth_shading,
                   "render.smooth_shading of the scene (interpolated normals on opaque surfaces): "
                   "on, off, or spec (as the spec says)")
      ->check(CLI::IsMember({"spec", "on", "off"}))
      ->capture_default_str();
  render
      ->add_option("--adaptive-max-spp",
                   options->adaptive_max_spp,
                   "render.adaptive_max_samples_per_pixel of the scene (adaptive sampling up to "
                   "this many samples per pixel; <= --spp: off); < 0 = as the spec says")
      ->check(CLI::Range(-1, 65536))
      ->capture_default_str();
  render
      ->add_option("--adaptive-noise-grey",
                   options->adaptive_noise_grey,
                   "render.adaptive_noise_grey of the scene (the noise, grey levels, above which a "
                   "pixel gets more samples); <= 0 = as the spec says")
      ->capture_default_str();
  render->add_option("--threads", options->threads, "Worker threads; 0 = all cores")
      ->check(NonNegative())
      ->capture_default_str();
  render
      ->add_option("--reference-spp",
                   options->reference_spp,
                   "Samples per pixel of the noise reference; 0 = skip the noise measurement")
      ->check(CLI::Range(0, 65536))
      ->capture_default_str();
  render->add_option("--crop", options->crop_px, "Side of the noise crop, px")
      ->check(CLI::Range(8, 4096))
      ->capture_default_str();
  render->add_option("--pairs", options->dataset_pairs, "Pairs of the projected dataset")
      ->check(Positive())
      ->capture_default_str();
  render->add_option("--cores", options->cores, "Cores of the projection")
      ->check(Positive())
      ->capture_default_str();
  render->add_option("--images", options->images_dir, "Folder for left.png and the noise crops");
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
