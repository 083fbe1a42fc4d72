#include "sim/sensor.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "sim/sampling.h"

namespace palletlab::sim {
namespace {

void CheckSensor(const scenes::Sensor& s) {
  if (!(s.exposure >= 0.0 && std::isfinite(s.exposure)))
    throw std::invalid_argument("sensor.exposure must be finite and >= 0");
  if (!(s.full_well_electrons > 0.0 &&
        s.full_well_electrons <= scenes::Sensor::kMaxFullWellElectrons))
    throw std::invalid_argument("sensor.full_well_electrons must lie in (0, 1e9]");
  if (!(s.read_noise_electrons >= 0.0))
    throw std::invalid_argument("sensor.read_noise_electrons must be >= 0");
  if (!(s.gain >= 0.0 && std::isfinite(s.gain)))
    throw std::invalid_argument("sensor.gain must be finite and >= 0");
  if (s.bits < 1 || s.bits > 16) throw std::invalid_argument("sensor.bits must lie in [1, 16]");
  if (!(s.defocus_blur_px >= 0.0 && s.defocus_blur_px <= scenes::Sensor::kMaxDefocusBlurPx))
    throw std::invalid_argument("sensor.defocus_blur_px must lie in [0, 100]");
  if (!(s.vignetting >= 0.0 && s.vignetting < 1.0))
    throw std::invalid_argument("sensor.vignetting must lie in [0, 1)");
}

}  // namespace

std::vector<std::uint8_t> ApplySensor(const scenes::Sensor& sensor,
                                      int width,
                                      int height,
                                      const std::vector<float>& radiance_rgb,
                                      std::uint64_t seed,
                                      int camera_index) {
  CheckSensor(sensor);
  if (width <= 0 || height <= 0 || radiance_rgb.size() != static_cast<size_t>(width) * height * 3) {
    throw std::invalid_argument("ApplySensor: radiance_rgb must hold width × height × 3 values");
  }
  const int channels = sensor.rgb ? 3 : 1;
  cv::Mat signal(height, width, CV_32FC(channels));
  for (int y = 0; y < height; ++y) {
    float* row = signal.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      const float* rgb = &radiance_rgb[(static_cast<size_t>(y) * width + x) * 3];
      if (channels == 3) {
        for (int c = 0; c < 3; ++c) row[3 * x + c] = rgb[c];
      } else {
        row[x] = Luminance(rgb[0], rgb[1], rgb[2]);
      }
    }
  }
  // Optics before the sensor: defocus, then the lens's fall-off towards the corners.
  if (sensor.defocus_blur_px > 0.0) {
    cv::GaussianBlur(
        signal, signal, cv::Size(0, 0), sensor.defocus_blur_px, 0.0, cv::BORDER_REFLECT);
  }
  const double cx = 0.5 * (width - 1);
  const double cy = 0.5 * (height - 1);
  const double r2_corner = std::max(cx * cx + cy * cy, 1.0);

  const double max_value = std::ldexp(1.0, sensor.bits) - 1.0;
  std::vector<std::uint8_t> pixels(static_cast<size_t>(width) * height * channels);
  // Rows in parallel: every pixel has its own noise stream, so the order does not matter.
  tbb::parallel_for(0, height, [&](int y) {
    const float* row = signal.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      const double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / r2_corner;
      const double fall_off = 1.0 - sensor.vignetting * r2;
      const std::int64_t pixel_index = static_cast<std::int64_t>(y) * width + x;
      for (int c = 0; c < channels; ++c) {
        PixelSampler noise(seed, camera_index, pixel_index, c, RandomPurpose::kSensorNoise);
        const double mean_electrons = std::max(
            0.0, sensor.exposure * row[channels * x + c] * fall_off * sensor.full_well_electrons);
        double electrons = mean_electrons;
        // A mean this far above the full well saturates whatever the draw, and would make the
        // Poisson draw loop without end once beyond its 64-bit range (a huge exposure).
        const bool saturated = mean_electrons > sensor.full_well_electrons +
                                                    10.0 * (std::sqrt(sensor.full_well_electrons) +
                                                            sensor.read_noise_electrons) +
                                                    100.0;
        if (sensor.shot_noise && mean_electrons > 0.0 && !saturated) {
          std::poisson_distribution<std::int64_t> poisson(mean_electrons);
          electrons = static_cast<double>(poisson(noise));
        }
        if (sensor.read_noise_electrons > 0.0) {
          std::normal_distribution<double> read(0.0, sensor.read_noise_electrons);
          electrons += read(noise);
        }
        electrons = std::clamp(electrons, 0.0, sensor.full_well_electrons);  // saturation
        const double value =
            std::clamp(std::round(sensor.gain * electrons / sensor.full_well_electrons * max_value),
                       0.0,
                       max_value);
        pixels[static_cast<size_t>(pixel_index) * channels + c] = static_cast<std::uint8_t>(
            sensor.bits == 8 ? value : std::round(value * 255.0 / max_value));
      }
    }
  });
  return pixels;
}

scenes::GrayImage GrayOfSensorPixels(int width,
                                     int height,
                                     int channels,
                                     const std::vector<std::uint8_t>& pixels) {
  if (channels != 1 && channels != 3)
    throw std::invalid_argument("GrayOfSensorPixels: channels must be 1 or 3");
  scenes::GrayImage gray = scenes::MakeImage<std::uint8_t>(width, height);
  const size_t count = gray.pixels.size();
  if (pixels.size() != count * static_cast<size_t>(channels))
    throw std::invalid_argument("GrayOfSensorPixels: pixel buffer of the wrong size");
  if (channels == 1) return {width, height, pixels};
  for (size_t i = 0; i < count; ++i) {
    const int r = pixels[3 * i], g = pixels[3 * i + 1], b = pixels[3 * i + 2];
    gray.pixels[i] = static_cast<std::uint8_t>((299 * r + 587 * g + 114 * b + 500) / 1000);
  }
  return gray;
}

}  // namespace palletlab::sim
