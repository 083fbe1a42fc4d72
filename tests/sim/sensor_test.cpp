#include "sim/sensor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace palletlab::sim {
namespace {

scenes::Sensor Noiseless() {
  scenes::Sensor sensor;
  sensor.shot_noise = false;
  sensor.read_noise_electrons = 0.0;
  return sensor;
}

std::vector<float> Constant(int width, int height, float r, float g, float b) {
  std::vector<float> image;
  for (int i = 0; i < width * height; ++i) image.insert(image.end(), {r, g, b});
  return image;
}

TEST(ApplySensor, WithoutNoiseQuantisationIsExact) {
  scenes::Sensor sensor = Noiseless();
  sensor.exposure = 0.8;
  sensor.gain = 1.25;
  constexpr int kWidth = 64;
  std::vector<float> radiance;
  for (int x = 0; x < kWidth; ++x) {
    const float v = 1.2f * x / (kWidth - 1);  // up to beyond saturation
    radiance.insert(radiance.end(), {v, v, v});
  }
  const std::vector<std::uint8_t> pixels = ApplySensor(sensor, kWidth, 1, radiance, 1, 0);
  ASSERT_EQ(pixels.size(), static_cast<size_t>(kWidth));
  for (int x = 0; x < kWidth; ++x) {
    const std::size_t i = 3 * static_cast<std::size_t>(x);
    const double grey = Luminance(radiance[i], radiance[i + 1], radiance[i + 2]);
    // Saturation at the full well, then gain, then the 8-bit range.
    const double electrons_fraction = std::min(0.8 * grey, 1.0);
    const double expected = std::min(255.0, std::round(1.25 * electrons_fraction * 255.0));
    EXPECT_EQ(pixels[x], expected) << "x " << x;
  }
}

TEST(ApplySensor, GreyIsRec709LuminanceAndRgbKeepsChannels) {
  scenes::Sensor sensor = Noiseless();
  const std::vector<float> radiance = Constant(2, 2, 0.2f, 0.6f, 1.0f);
  const auto grey = ApplySensor(sensor, 2, 2, radiance, 1, 0);
  EXPECT_EQ(grey[0], std::round(255.0 * (0.2126 * 0.2 + 0.7152 * 0.6 + 0.0722 * 1.0)));
  sensor.rgb = true;
  const auto rgb = ApplySensor(sensor, 2, 2, radiance, 1, 0);
  ASSERT_EQ(rgb.size(), 12u);
  EXPECT_EQ(rgb[0], 51);
  EXPECT_EQ(rgb[1], 153);
  EXPECT_EQ(rgb[2], 255);
}

// With a full well of 255 electrons one electron is one grey level, so the 8-bit image shows the
// electron counts themselves.
TEST(ApplySensor, ShotNoiseVarianceEqualsTheMeanInElectrons) {
  scenes::Sensor sensor = Noiseless();
  sensor.shot_noise = true;
  sensor.full_well_electrons = 255.0;
  constexpr int kSide = 128;
  const double mean_electrons = 100.0;
  const auto pixels = ApplySensor(
      sensor, kSide, kSide, Constant(kSide, kSide, 100.0f / 255, 100.0f / 255, 100.0f / 255), 3, 0);
  double sum = 0.0;
  double sum2 = 0.0;
  for (const std::uint8_t p : pixels) {
    sum += p;
    sum2 += static_cast<double>(p) * p;
  }
  const double mean = sum / pixels.size();
  const double variance = sum2 / pixels.size() - mean * mean;
  EXPECT_NEAR(mean, mean_electrons, 0.5);
  EXPECT_NEAR(variance, mean_electrons, 0.05 * mean_electrons);
}

TEST(ApplySensor, ReadNoiseAddsItsVariance) {
  scenes::Sensor sensor = Noiseless();
  sensor.full_well_electrons = 255.0;
  sensor.read_noise_electrons = 6.0;
  constexpr int kSide = 128;
  const auto pixels =
      ApplySensor(sensor, kSide, kSide, Constant(kSide, kSide, 0.4f, 0.4f, 0.4f), 3, 1);
  double sum = 0.0;
  double sum2 = 0.0;
  for (const std::uint8_t p : pixels) {
    sum += p;
    sum2 += static_cast<double>(p) * p;
  }
  const double mean = sum / pixels.size();
  // Gaussian σ² plus the rounding's 1/12.
  EXPECT_NEAR(sum2 / pixels.size() - mean * mean, 36.0 + 1.0 / 12, 0.05 * 36.0);
}

double Mean(const std::vector<std::uint8_t>& pixels) {
  double sum = 0.0;
  for (const std::uint8_t p : pixels) sum += p;
  return sum / pixels.size();
}

double Variance(const std::vector<std::uint8_t>& pixels) {
  const double mean = Mean(pixels);
  double sum2 = 0.0;
  for (const std::uint8_t p : pixels) sum2 += (p - mean) * (p - mean);
  return sum2 / pixels.size();
}

// The photon transfer curve of a flat patch with shot and read noise and a gain: with
// k = gain · 255 / full well grey levels per electron, the variance of the grey value is
// k · mean (shot noise: Poisson electrons) + (k σ_read)² + 1/12 (rounding), at every level.
TEST(ApplySensor, FlatPatchVarianceIsGainTimesSignalPlusReadNoiseSquared) {
  scenes::Sensor sensor;
  sensor.shot_noise = true;
  sensor.read_noise_electrons = 8.0;
  sensor.full_well_electrons = 1000.0;
  sensor.gain = 2.0;
  const double k = sensor.gain * 255.0 / sensor.full_well_electrons;  // 0.51 grey levels / e⁻
  constexpr int kSide = 128;
  for (const double electrons : {50.0, 150.0, 300.0}) {
    const float radiance = static_cast<float>(electrons / sensor.full_well_electrons);
    const auto pixels = ApplySensor(
        sensor, kSide, kSide, Constant(kSide, kSide, radiance, radiance, radiance), 9, 0);
    const double mean = Mean(pixels);
    const double expected_variance =
        k * mean + std::pow(k * sensor.read_noise_electrons, 2) + 1.0 / 12;
    EXPECT_NEAR(mean, k * electrons, 0.01 * k * electrons) << electrons << " e-";
    // 16384 samples: the variance estimate's own relative σ is √(2/N) ≈ 1.1 %.
    EXPECT_NEAR(Variance(pixels), expected_variance, 0.05 * expected_variance)
        << electrons << " e-";
  }
}

// A one-pixel bright line blurred by the defocus Gaussian: each row's profile has the Gaussian's
// variance σ² and keeps the line's energy.
TEST(ApplySensor, DefocusBlurSpreadsALineByItsSigma) {
  scenes::Sensor sensor = Noiseless();
  sensor.defocus_blur_px = 1.5;
  constexpr int kSide = 33;
  std::vector<float> radiance = Constant(kSide, kSide, 0.0f, 0.0f, 0.0f);
  for (int y = 0; y < kSide; ++y) {
    for (int c = 0; c < 3; ++c) radiance[3 * (static_cast<size_t>(y) * kSide + 16) + c] = 3.0f;
  }
  const auto pixels = ApplySensor(sensor, kSide, kSide, radiance, 1, 0);
  const std::uint8_t* row = &pixels[std::size_t{16} * kSide];
  double sum = 0.0, moment = 0.0;
  for (int x = 0; x < kSide; ++x) {
    sum += row[x];
    moment += row[x] * (x - 16.0) * (x - 16.0);
  }
  EXPECT_NEAR(sum, 3.0 * 255, 0.01 * 3.0 * 255);  // energy, to the rounding of 13 taps
  EXPECT_NEAR(moment / sum, 1.5 * 1.5, 0.03 * 1.5 * 1.5);
  // Without blur the line stays one pixel wide.
  sensor.defocus_blur_px = 0.0;
  const auto sharp = ApplySensor(sensor, kSide, kSide, radiance, 1, 0);
  EXPECT_EQ(sharp[16 * kSide + 15], 0);
  EXPECT_EQ(sharp[16 * kSide + 16], 255);
}

// Vignetting 1 − v (r / r_corner)²: half way (in r²) to the corner the fall-off is v / 2.
TEST(ApplySensor, VignettingFallsOffWithTheSquaredRadius) {
  scenes::Sensor sensor = Noiseless();
  sensor.vignetting = 0.4;
  constexpr int kSide = 33;  // centre (16, 16); r²_corner = 512
  const auto pixels =
      ApplySensor(sensor, kSide, kSide, Constant(kSide, kSide, 0.5f, 0.5f, 0.5f), 1, 0);
  // (16, 0) and (0, 16): r² = 256, half of the corner's.
  EXPECT_EQ(pixels[16], std::round(0.5 * 255 * (1 - 0.2)));
  EXPECT_EQ(pixels[std::size_t{16} * kSide], std::round(0.5 * 255 * (1 - 0.2)));
  EXPECT_EQ(pixels[kSide * kSide - 1], std::round(0.5 * 255 * (1 - 0.4)));
}

TEST(ApplySensor, NoiseIsDeterministicPerCameraAndSeed) {
  scenes::Sensor sensor;
  const std::vector<float> radiance = Constant(32, 32, 0.3f, 0.3f, 0.3f);
  EXPECT_EQ(ApplySensor(sensor, 32, 32, radiance, 5, 0),
            ApplySensor(sensor, 32, 32, radiance, 5, 0));
  EXPECT_NE(ApplySensor(sensor, 32, 32, radiance, 5, 0),
            ApplySensor(sensor, 32, 32, radiance, 5, 1));
  EXPECT_NE(ApplySensor(sensor, 32, 32, radiance, 5, 0),
            ApplySensor(sensor, 32, 32, radiance, 6, 0));
}

TEST(ApplySensor, VignettingDarkensCornersAndBlurKeepsFlatImagesFlat) {
  scenes::Sensor sensor = Noiseless();
  sensor.vignetting = 0.4;
  sensor.defocus_blur_px = 1.5;
  constexpr int kSide = 33;
  const auto pixels =
      ApplySensor(sensor, kSide, kSide, Constant(kSide, kSide, 0.5f, 0.5f, 0.5f), 1, 0);
  EXPECT_EQ(pixels[16 * kSide + 16], std::round(0.5 * 255));  // centre: no fall-off
  EXPECT_EQ(pixels[0], std::round(0.5 * 255 * (1 - 0.4)));    // corner: 1 − v
}

TEST(ApplySensor, RejectsBadInput) {
  EXPECT_THROW(ApplySensor(scenes::Sensor{}, 4, 4, std::vector<float>(10), 1, 0),
               std::invalid_argument);
  scenes::Sensor bad;
  bad.vignetting = 1.0;
  EXPECT_THROW(ApplySensor(bad, 1, 1, std::vector<float>(3), 1, 0), std::invalid_argument);
}

TEST(ApplySensor, AnExposureFarBeyondTheFullWellSaturatesAtOnce) {
  // A mean of 10²⁰ electrons lies beyond the Poisson draw's 64-bit range, where it loops
  // without end; the pixel saturates whatever the draw.
  scenes::Sensor sensor;
  sensor.exposure = 1e16;
  const std::vector<std::uint8_t> pixels =
      ApplySensor(sensor, 2, 1, Constant(2, 1, 1.0f, 1.0f, 1.0f), 1, 0);
  EXPECT_EQ(pixels, std::vector<std::uint8_t>({255, 255}));
  // Just above the full well the shot noise still draws, and the pixel still saturates.
  sensor.exposure = 1.05;
  EXPECT_EQ(ApplySensor(sensor, 2, 1, Constant(2, 1, 1.0f, 1.0f, 1.0f), 1, 0),
            std::vector<std::uint8_t>({255, 255}));
}

TEST(ApplySensor, RejectsAFullWellOrADefocusBeyondAnyCamera) {
  scenes::Sensor well;
  well.full_well_electrons = 1e25;
  EXPECT_THROW(ApplySensor(well, 1, 1, std::vector<float>(3), 1, 0), std::invalid_argument);
  scenes::Sensor blur;
  blur.defocus_blur_px = 1e4;
  EXPECT_THROW(ApplySensor(blur, 1, 1, std::vector<float>(3), 1, 0), std::invalid_argument);
}

TEST(GrayOfSensorPixels, KeepsGreyAndTakesRec601LumaOfRgb) {
  const std::vector<std::uint8_t> grey = {0, 17, 255, 128};
  EXPECT_EQ(GrayOfSensorPixels(2, 2, 1, grey).pixels, grey);
  // Pure red, green, blue and white: 0.299, 0.587, 0.114 and 1 of 255, rounded.
  const std::vector<std::uint8_t> rgb = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  EXPECT_EQ(GrayOfSensorPixels(2, 2, 3, rgb).pixels, (std::vector<std::uint8_t>{76, 150, 29, 255}));
  EXPECT_THROW(GrayOfSensorPixels(2, 2, 2, rgb), std::invalid_argument);
  EXPECT_THROW(GrayOfSensorPixels(2, 2, 3, grey), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::sim
