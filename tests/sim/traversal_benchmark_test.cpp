#include "sim/traversal_benchmark.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "scenes/scene.h"
#include "sim/embree_scene.h"
#include "sim/lights.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::sim {
namespace {

using testing::IsNear;

TEST(TimeBareTraversal, TracesExactlyTheWorkloadOnTheDefaultScene) {
  const scenes::Scene scene = scenes::DefaultScene();
  const RenderInput input = BuildRenderInput(scene, {});
  TraversalWorkload workload;
  workload.camera_rays = 3000;
  workload.bounce_rays = 2000;
  workload.shadow_rays = 1000;
  workload.samples_per_pixel = 4;
  const TraversalTiming timing = TimeBareTraversal(input, scene.rig.left, workload);
  EXPECT_EQ(timing.rays, 6000);
  // Camera rays all see the pallet (it fills the image); bounce rays go up into nothing; shadow
  // rays from the pallet top to the tubes are not blocked.
  EXPECT_GE(timing.hits, 3000);
  EXPECT_LE(timing.hits, 3000 + 100);
  EXPECT_GE(timing.seconds, 0.0);
  EXPECT_NEAR(
      timing.seconds, timing.camera_seconds + timing.bounce_seconds + timing.shadow_seconds, 1e-9);
  // The CPU time is the tasks' own thread time: some, and no more than the threads could spend
  // in the timed wall time (the process clock also counted workers spinning for work).
  const int threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  EXPECT_GT(timing.cpu_seconds, 0.0);
  EXPECT_LE(timing.cpu_seconds, threads * timing.seconds + 1e-3);
}

TEST(TimeBareTraversal, RejectsNegativeCounts) {
  const scenes::Scene scene = scenes::DefaultScene();
  TraversalWorkload workload;
  workload.bounce_rays = -1;
  EXPECT_THROW(TimeBareTraversal(BuildRenderInput(scene, {}), scene.rig.left, workload),
               std::invalid_argument);
}

// IntersectCoherent (used for a pixel's camera rays) must give exactly what Intersect gives, ray
// by ray, across its internal batches of 64, and CountHits must count the same hits, coherent or
// not.
TEST(EmbreeScene, CoherentIntersectionEqualsSingleRays) {
  EmbreeScene scene;
  const cad::TriangleMesh square{{{-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}},
                                 {{0, 1, 2}, {0, 2, 3}}};
  const int mesh = scene.AddMesh(square);
  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
  world_from_part.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  scene.AddInstance(mesh, world_from_part);
  scene.Commit();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> spread(-0.12, 0.12);
  std::vector<Ray> rays;
  for (int i = 0; i < 150; ++i) {
    rays.push_back({Eigen::Vector3d(0, 0, 500), Eigen::Vector3d(spread(rng), spread(rng), -1)});
  }
  std::vector<std::optional<RayHit>> hits(rays.size());
  scene.IntersectCoherent(rays, hits);
  std::int64_t expected_hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const std::optional<RayHit> single = scene.Intersect(rays[i]);
    ASSERT_EQ(hits[i].has_value(), single.has_value()) << "ray " << i;
    if (!single) continue;
    ++expected_hits;
    EXPECT_EQ(hits[i]->t, single->t);
    EXPECT_EQ(hits[i]->triangle, single->triangle);
    EXPECT_THAT(hits[i]->normal_world, IsNear(single->normal_world, 0.0));
  }
  EXPECT_GT(expected_hits, 10);
  EXPECT_LT(expected_hits, 150);  // some rays miss the square
  EXPECT_EQ(scene.CountHits(rays, false), expected_hits);
  EXPECT_EQ(scene.CountHits(rays, true), expected_hits);
  // Coherent batches (150 = 9 × 16 + 6 and 2 × 64 + 22: a short last batch).
  EXPECT_EQ(scene.CountHits(rays, false, 16), expected_hits);
  EXPECT_EQ(scene.CountHits(rays, false, 64), expected_hits);
  std::vector<std::optional<RayHit>> too_few(3);
  EXPECT_THROW(scene.IntersectCoherent(rays, too_few), std::invalid_argument);
}

// Stratified pick numbers, remapped, are stratified numbers for each chosen light.
TEST(LightSet, RemapPickSpreadsEachLightsShareOverTheUnitInterval) {
  const LightSet lights(scenes::DefaultScene().lights);
  ASSERT_EQ(lights.Size(), 3);
  const int n = 3000;
  std::vector<std::vector<float>> remapped(lights.Size());
  for (int k = 0; k < n; ++k) {
    const float u = (k + 0.5f) / n;
    float pdf = 0.0f;
    const int light = lights.Pick(u, pdf);
    const float r = lights.RemapPick(light, u);
    ASSERT_GE(r, 0.0f);
    ASSERT_LT(r, 1.0f);
    if (!remapped[light].empty()) {
      ASSERT_GT(r, remapped[light].back());  // increasing
    }
    remapped[light].push_back(r);
  }
  for (int light = 0; light < lights.Size(); ++light) {
    const auto& values = remapped[light];
    ASSERT_FALSE(values.empty());
    EXPECT_NEAR(static_cast<double>(values.size()) / n, lights.PickProbability(light), 1e-3);
    // Evenly spread: the first and last values sit half a step from the ends.
    const double step = 1.0 / static_cast<double>(values.size());
    EXPECT_NEAR(values.front(), 0.5 * step, step);
    EXPECT_NEAR(values.back(), 1.0 - 0.5 * step, step);
  }
}

}  // namespace
}  // namespace palletlab::sim
