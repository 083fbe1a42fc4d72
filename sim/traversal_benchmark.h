// The ceiling of the render benchmark (issue 5 "Speed"): how fast bare Embree traversal handles as
// many rays as the renderer traced, on the same scene, in the same process. The rays are
// synthetic but shaped like the renderer's: jittered camera rays (spp per pixel, coherent, in
// pixel order, traced as the renderer traces them: a pixel's samples in batches of
// kCameraRayBatch through rtcIntersect1M flagged coherent), bounce rays in cosine-weighted
// directions from surface points that camera rays hit (incoherent), and shadow rays from those
// points to points sampled on the lights (occlusion queries with a finite t_far; towards the
// environment, unbounded). Only the traversal calls are timed, never the ray generation.
#pragma once

#include <cstdint>
#include <ostream>

#include "scenes/pinhole_camera.h"
#include "sim/renderer.h"

namespace palletlab::sim {

struct TraversalWorkload {
  std::int64_t camera_rays = 0;  // closest-hit queries through the pixels
  std::int64_t bounce_rays = 0;  // closest-hit queries from surface points
  std::int64_t shadow_rays = 0;  // occlusion queries towards the lights
  int samples_per_pixel = 16;    // camera rays per pixel before moving to the next pixel
  std::uint64_t seed = 1;

  // Throws std::invalid_argument for negative counts or samples_per_pixel < 1.
  void Check() const;
};

struct TraversalTiming {
  std::int64_t rays = 0;     // traced: the sum of the workload's counts
  std::int64_t hits = 0;     // of those, rays that hit (closest hit) or were blocked (occlusion)
  double seconds = 0.0;      // wall-clock time inside the traversal calls, all threads together
  double cpu_seconds = 0.0;  // CPU time of the threads inside them, all threads summed
  double camera_seconds = 0.0;
  double bounce_seconds = 0.0;
  double shadow_seconds = 0.0;

  double RaysPerSecond() const { return seconds > 0.0 ? rays / seconds : 0.0; }
  // Per CPU-second: robust against other processes sharing the cores.
  double RaysPerCpuSecond() const { return cpu_seconds > 0.0 ? rays / cpu_seconds : 0.0; }
};

// Builds the Embree scene of `input` (as Renderer does) and traces `workload` through `camera`,
// in parallel (TBB, the current thread limit) in chunks of 64 Ki rays. Throws
// std::invalid_argument for an invalid input, camera or workload, and std::runtime_error when no
// camera ray hits the scene (no surface points for secondary rays).
TraversalTiming TimeBareTraversal(const RenderInput& input,
                                  const scenes::PinholeCamera& camera,
                                  const TraversalWorkload& workload);

std::ostream& operator<<(std::ostream& os, const TraversalTiming& timing);

}  // namespace palletlab::sim
