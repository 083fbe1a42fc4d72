// Noise renders (sim/noise_renders.h): repeat 0 is the renderer's own image, other repeats have
// independent sensor noise on the same radiance.
#include "sim/noise_renders.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "scenes/scene.h"

namespace palletlab::sim {
namespace {

TEST(NoiseRenders, RepeatZeroIsTheRenderAndRepeatsAreIndependent) {
  scenes::Scene scene = scenes::DefaultScene();
  scene.render.samples_per_pixel = 1;
  for (scenes::PinholeCamera* camera : {&scene.rig.left, &scene.rig.right}) {
    camera->width_px = 48;  // a small crop of the default rig's view
    camera->height_px = 48;
    camera->intrinsics.cx = 23.5;
    camera->intrinsics.cy = 23.5;
  }
  const StereoRadiance radiance = RenderStereoRadiance(scene, scenes::ResolvedScene{});
  EXPECT_EQ(NoiseSeed(scene.render.seed, 0), scene.render.seed);
  EXPECT_NE(NoiseSeed(scene.render.seed, 1), NoiseSeed(scene.render.seed, 2));
  EXPECT_THROW(NoiseSeed(1, -1), std::invalid_argument);
  const scenes::GrayImage first = NoisyGrayImage(radiance, radiance.left, 0, 0);
  EXPECT_EQ(first.pixels, radiance.left.pixels);  // the renderer's own sensor output
  const scenes::GrayImage second = NoisyGrayImage(radiance, radiance.left, 0, 1);
  const scenes::GrayImage third = NoisyGrayImage(radiance, radiance.left, 0, 2);
  ASSERT_EQ(second.pixels.size(), first.pixels.size());
  int differ = 0;
  double mean_first = 0.0, mean_second = 0.0;
  for (size_t i = 0; i < first.pixels.size(); ++i) {
    differ += second.pixels[i] != third.pixels[i] ? 1 : 0;
    mean_first += first.pixels[i];
    mean_second += second.pixels[i];
  }
  const double n = static_cast<double>(first.pixels.size());
  EXPECT_GT(differ, static_cast<int>(n / 4));         // independent noise
  EXPECT_NEAR(mean_first / n, mean_second / n, 1.0);  // on the same radiance, grey levels
}

}  // namespace
}  // namespace palletlab::sim
