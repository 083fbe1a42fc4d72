// The camera sensor model (DESIGN §4.2; the thesis's 8-bit grey cameras, §4.2.1, §6.2): linear
// radiance → optics (defocus blur, vignetting) → expected electrons (exposure × radiance × full
// well) → photon shot noise (Poisson) and read noise (Gaussian) → saturation at the full well →
// gain → quantisation. Noise is drawn from per-pixel counter-based streams (sim/sampling.h), so
// the image does not depend on thread count or order.
#pragma once

#include <cstdint>
#include <vector>

#include "scenes/image_png.h"
#include "scenes/scene.h"

namespace palletlab::sim {

// Rec. 709 luminance of linear RGB: the grey value of a grey camera.
inline float Luminance(float r, float g, float b) {
  return 0.2126f * r + 0.7152f * g + 0.0722f * b;
}

// Turns a linear radiance image (`radiance_rgb`, width × height × 3, row-major) into the 8-bit
// image a camera writes: one channel (grey, Rec. 709 luminance) unless sensor.rgb. The digital
// value is gain × electrons / full well × (2^bits − 1), rounded and clipped to [0, 2^bits − 1];
// for bits ≠ 8 the quantised value is rescaled to 8 bits for storage. Vignetting multiplies the
// irradiance by 1 − v · (r / r_corner)², r the distance from the image centre. Noise streams are
// keyed by (seed, camera_index, pixel, channel). Throws std::invalid_argument for a sensor with
// out-of-range fields or a radiance buffer of the wrong size.
std::vector<std::uint8_t> ApplySensor(const scenes::Sensor& sensor,
                                      int width,
                                      int height,
                                      const std::vector<float>& radiance_rgb,
                                      std::uint64_t seed,
                                      int camera_index);

// The grey image stored for a sensor's output `pixels` (width × height × channels, channels 1 or
// 3): a grey sensor's pixels as they are, an RGB sensor's as Rec. 601 luma, rounded (what
// datasets write to gray_left/ and gray_right/). Throws std::invalid_argument for other channel
// counts or a buffer of the wrong size.
scenes::GrayImage GrayOfSensorPixels(int width,
                                     int height,
                                     int channels,
                                     const std::vector<std::uint8_t>& pixels);

}  // namespace palletlab::sim
