// Repeated renders of one stereo frame that differ only in sensor noise (thesis §4.4.6: "in each
// position 10 image pairs are taken"): the linear radiance of both cameras is path traced once
// and the sensor model (sim/sensor.h) applied with independent noise seeds. This is exact, not an
// approximation: the sensor is the only stage after the radiance that draws random numbers, so a
// full re-render with another sensor seed gives the same images bit for bit, at 1/N of the cost.
#pragma once

#include <cstdint>
#include <ostream>

#include "scenes/image_png.h"
#include "scenes/scene.h"
#include "scenes/scene_geometry.h"
#include "sim/renderer.h"

namespace palletlab::sim {

// The noise-free linear radiance of both cameras of a frame.
struct StereoRadiance {
  RenderedImage left;   // camera index 0
  RenderedImage right;  // camera index 1
  scenes::Sensor sensor;
  std::uint64_t render_seed = 0;  // the frame's RenderSettings::seed
};

// Path traces both cameras of `scene` (resolved as `resolved`) as the dataset generator does
// (sim/dataset_generation.h RenderFrameTruth, same render input and camera indices).
StereoRadiance RenderStereoRadiance(const scenes::Scene& scene,
                                    const scenes::ResolvedScene& resolved,
                                    const RendererOptions& options = {});

// The sensor noise seed of repeat `repeat` (0, 1, ...): repeat 0 is the frame's own seed (its
// images are the dataset's), repeat k > 0 a seed derived from it by a 64-bit mix, independent.
std::uint64_t NoiseSeed(std::uint64_t render_seed, int repeat);

// The 8-bit grey image of `image` (one camera of `radiance`) with the noise of repeat `repeat`;
// RGB sensors are reduced to luma as the dataset writer does. Throws std::invalid_argument for a
// negative repeat.
scenes::GrayImage NoisyGrayImage(const StereoRadiance& radiance,
                                 const RenderedImage& image,
                                 int camera_index,
                                 int repeat);

}  // namespace palletlab::sim
