#include "sim/noise_renders.h"

#include <stdexcept>
#include <utility>
#include <vector>

#include "scenes/material.h"
#include "sim/sampling.h"
#include "sim/sensor.h"

namespace palletlab::sim {

StereoRadiance RenderStereoRadiance(const scenes::Scene& scene,
                                    const scenes::ResolvedScene& resolved,
                                    const RendererOptions& options) {
  std::vector<PlacedMesh> placed;
  for (const scenes::ResolvedPart& part : resolved.parts) {
    placed.push_back({&part.part->mesh,
                      part.world_from_part,
                      scenes::ResolveMaterial(part.material, scene.materials)});
  }
  const RenderInput input = BuildRenderInput(scene, placed);
  const Renderer renderer(input, options);
  StereoRadiance radiance;
  radiance.left = renderer.Render(scene.rig.left, 0);
  radiance.right = renderer.Render(scene.rig.right, 1);
  radiance.sensor = scene.sensor;
  radiance.render_seed = scene.render.seed;
  return radiance;
}

std::uint64_t NoiseSeed(std::uint64_t render_seed, int repeat) {
  if (repeat < 0) throw std::invalid_argument("NoiseSeed: repeat must be >= 0");
  if (repeat == 0) return render_seed;
  // A distinct key per repeat; PixelSampler hashes it again with purpose, camera and pixel.
  return HashKeys(HashKeys(render_seed, 0x6e6f697365ull /* "noise" */),
                  static_cast<std::uint64_t>(repeat));
}

scenes::GrayImage NoisyGrayImage(const StereoRadiance& radiance,
                                 const RenderedImage& image,
                                 int camera_index,
                                 int repeat) {
  const std::vector<std::uint8_t> pixels = ApplySensor(radiance.sensor,
                                                       image.width,
                                                       image.height,
                                                       image.radiance_rgb,
                                                       NoiseSeed(radiance.render_seed, repeat),
                                                       camera_index);
  return GrayOfSensorPixels(image.width, image.height, radiance.sensor.rgb ? 3 : 1, pixels);
}

}  // namespace palletlab::sim
