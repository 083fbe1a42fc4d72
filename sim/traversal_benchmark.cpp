#include "sim/traversal_benchmark.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <time.h>  // clock_gettime, CLOCK_THREAD_CPUTIME_ID (POSIX)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

#include "sim/camera_rays.h"
#include "sim/embree_scene.h"
#include "sim/lights.h"
#include "sim/materials.h"
#include "sim/sampling.h"

namespace palletlab::sim {
namespace {

constexpr std::int64_t kChunkRays = 1 << 16;
constexpr double kOffsetMm = 1e-2;  // as PathTracerOptions::ray_offset_mm

struct SurfacePoint {
  Eigen::Vector3d point_mm;
  Eigen::Vector3d normal;  // facing the camera
};

// CPU time of the calling thread, seconds.
double ThreadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

struct HitsAndCpu {
  std::int64_t hits = 0;
  double cpu_seconds = 0.0;
};

// Traces `count` rays made by `make(index, ray)` in chunks; only the traversal is timed. The CPU
// time is each task's own thread time around its traversal call, summed: the process CPU clock
// around the whole parallel call also counts TBB's workers spinning for work at its start and
// end, which on these short calls (a chunk takes about a millisecond) swung the rate by 2× from
// run to run.
double TraceChunks(const EmbreeScene& scene,
                   std::int64_t count,
                   bool occlusion,
                   int coherent_batch,
                   const std::function<void(std::int64_t, Ray&)>& make,
                   std::int64_t& hits,
                   double& cpu_seconds) {
  std::vector<Ray> chunk;
  double seconds = 0.0;
  for (std::int64_t first = 0; first < count; first += kChunkRays) {
    const std::int64_t n = std::min(kChunkRays, count - first);
    chunk.resize(static_cast<size_t>(n));
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, n, 4096), [&](const auto& range) {
      for (std::int64_t i = range.begin(); i != range.end(); ++i) make(first + i, chunk[i]);
    });
    const auto start = std::chrono::steady_clock::now();
    const HitsAndCpu traced = tbb::parallel_reduce(
        tbb::blocked_range<std::int64_t>(0, n, 1024),
        HitsAndCpu{},
        [&](const auto& range, HitsAndCpu sum) {
          const double cpu_start = ThreadCpuSeconds();
          sum.hits += scene.CountHits(
              std::span<const Ray>(chunk.data() + range.begin(), range.end() - range.begin()),
              occlusion,
              coherent_batch);
          sum.cpu_seconds += ThreadCpuSeconds() - cpu_start;
          return sum;
        },
        [](const HitsAndCpu& a, const HitsAndCpu& b) {
          return HitsAndCpu{a.hits + b.hits, a.cpu_seconds + b.cpu_seconds};
        });
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    hits += traced.hits;
    cpu_seconds += traced.cpu_seconds;
  }
  return seconds;
}

Ray Spawn(const SurfacePoint& p, const Eigen::Vector3d& direction) {
  Ray ray;
  ray.origin_mm = p.point_mm + kOffsetMm * p.normal;
  ray.direction = direction;
  return ray;
}

}  // namespace

void TraversalWorkload::Check() const {
  if (camera_rays < 0 || bounce_rays < 0 || shadow_rays < 0)
    throw std::invalid_argument("TraversalWorkload: ray counts must be >= 0");
  if (samples_per_pixel < 1)
    throw std::invalid_argument("TraversalWorkload.samples_per_pixel must be >= 1");
}

TraversalTiming TimeBareTraversal(const RenderInput& input,
                                  const scenes::PinholeCamera& camera,
                                  const TraversalWorkload& workload) {
  input.Check();
  workload.Check();
  EmbreeScene scene;
  std::vector<int> embree_mesh(input.meshes.size(), -1);
  for (const RenderObject& object : input.objects) {
    if (embree_mesh[object.mesh] < 0)
      embree_mesh[object.mesh] = scene.AddMesh(input.meshes[object.mesh]);
    scene.AddInstance(embree_mesh[object.mesh], object.world_from_object);
  }
  scene.Commit();
  const LightSet lights(input.lights);
  const CameraRays rays(camera);
  const int width = camera.width_px;
  const int height = camera.height_px;
  const std::int64_t pixels = static_cast<std::int64_t>(width) * height;

  // Surface points seen through every other pixel centre (both ways), for secondary rays.
  std::vector<SurfacePoint> points;
  for (int y = 0; y < height; y += 2) {
    for (int x = 0; x < width; x += 2) {
      const auto ray = rays.RayThrough(Eigen::Vector2d(x, y));
      if (!ray) continue;
      if (const auto hit = scene.Intersect(*ray)) {
        Eigen::Vector3d n = hit->normal_world;
        if (n.dot(ray->direction) > 0.0) n = -n;
        points.push_back({ray->origin_mm + hit->t * ray->direction, n});
      }
    }
  }
  if (points.empty() && workload.bounce_rays + workload.shadow_rays > 0)
    throw std::runtime_error("TimeBareTraversal: no camera ray hits the scene");
  const auto point_of = [&](std::int64_t i) -> const SurfacePoint& {
    // A fixed odd stride spreads consecutive rays over the image, as paths of a tile do.
    return points[static_cast<size_t>((i * 7919) % static_cast<std::int64_t>(points.size()))];
  };
  const auto cosine_direction = [](const SurfacePoint& p, PixelSampler& sampler) {
    const ShadingFrame frame = MakeShadingFrame(p.normal.cast<float>(), Eigen::Vector3f::UnitX());
    const Eigen::Vector2f u(sampler.Next1D(), sampler.Next1D());
    return frame.ToWorld(SampleCosineHemisphere(u)).cast<double>().normalized().eval();
  };

  TraversalTiming timing;
  const int spp = workload.samples_per_pixel;
  timing.camera_seconds = TraceChunks(
      scene,
      workload.camera_rays,
      false,
      // As the renderer: a pixel's samples in coherent batches. The batches line up with
      // pixels when spp is a multiple of the batch or divides it, except where TBB splits the
      // last, shorter chunk; a few straddling batches do not change the rate measurably.
      std::min(spp, kCameraRayBatch),
      [&](std::int64_t i, Ray& ray) {
        const std::int64_t pixel = (i / spp) % pixels;
        PixelSampler sampler(workload.seed, 0, pixel, i % spp);
        const std::int64_t row = pixel / width, column = pixel % width;
        const Eigen::Vector2d position(static_cast<double>(column) - 0.5 + sampler.Next1D(),
                                       static_cast<double>(row) - 0.5 + sampler.Next1D());
        const auto through = rays.RayThrough(position);
        ray = through ? *through : *rays.RayThrough(Eigen::Vector2d(pixel % width, pixel / width));
      },
      timing.hits,
      timing.cpu_seconds);
  timing.bounce_seconds = TraceChunks(
      scene,
      workload.bounce_rays,
      false,
      0,
      [&](std::int64_t i, Ray& ray) {
        PixelSampler sampler(workload.seed, 1, i, 0);
        const SurfacePoint& p = point_of(i);
        ray = Spawn(p, cosine_direction(p, sampler));
      },
      timing.hits,
      timing.cpu_seconds);
  timing.shadow_seconds = TraceChunks(
      scene,
      workload.shadow_rays,
      true,
      0,
      [&](std::int64_t i, Ray& ray) {
        PixelSampler sampler(workload.seed, 2, i, 0);
        const SurfacePoint& p = point_of(i);
        if (!lights.Empty()) {
          float pick_pdf = 0.0f;
          const int light = lights.Pick(sampler.Next1D(), pick_pdf);
          const Eigen::Vector2f u(sampler.Next1D(), sampler.Next1D());
          if (const auto sample = lights.Sample(light, p.point_mm, p.normal, u)) {
            ray = Spawn(p, sample->wi);
            if (std::isfinite(sample->distance_mm))
              ray.t_far = std::max(0.0, sample->distance_mm - 2.0 * kOffsetMm);
            return;
          }
        }
        ray = Spawn(p, cosine_direction(p, sampler));
      },
      timing.hits,
      timing.cpu_seconds);
  timing.rays = workload.camera_rays + workload.bounce_rays + workload.shadow_rays;
  timing.seconds = timing.camera_seconds + timing.bounce_seconds + timing.shadow_seconds;
  return timing;
}

std::ostream& operator<<(std::ostream& os, const TraversalTiming& timing) {
  return os << "TraversalTiming{" << timing.rays << " rays, " << timing.hits << " hits, "
            << timing.seconds << " s, " << timing.cpu_seconds << " CPU-s (camera "
            << timing.camera_seconds << ", bounce " << timing.bounce_seconds << ", shadow "
            << timing.shadow_seconds << ")}";
}

}  // namespace palletlab::sim
