#include "sim/sampling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

namespace palletlab::sim {
namespace {

TEST(PixelSampler, NumbersDoNotDependOnEvaluationOrder) {
  constexpr int kPixels = 256;
  constexpr int kDims = 8;
  std::vector<float> forward(std::size_t{kPixels} * kDims);
  for (int p = 0; p < kPixels; ++p) {
    PixelSampler sampler(7, 1, p, 3);
    for (int d = 0; d < kDims; ++d) forward[p * kDims + d] = sampler.Next1D();
  }
  std::vector<int> order(kPixels);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(5));
  for (const int p : order) {
    PixelSampler sampler(7, 1, p, 3);
    for (int d = 0; d < kDims; ++d) {
      EXPECT_EQ(sampler.Next1D(), forward[p * kDims + d]) << "pixel " << p << " dim " << d;
    }
  }
  // Random access by dimension agrees with sequential drawing.
  PixelSampler sampler(7, 1, 42, 3);
  EXPECT_EQ(static_cast<float>(sampler.Bits(5) >> 40) * 0x1.0p-24f, forward[42 * kDims + 5]);
}

TEST(PixelSampler, PixelKeyAndDimensionTableGiveTheSameNumbersAsTheFullHash) {
  // The renderer hashes the pixel's part of the key once (PixelStreamKey) and Bits looks the
  // dimension's hash up in a table below kDimensionTableSize: neither may change a number.
  const std::uint64_t pixel_key = PixelStreamKey(9, 1, 1234, RandomPurpose::kPathTracing);
  for (const std::int64_t sample : {0, 5, 255}) {
    PixelSampler full(9, 1, 1234, sample);
    PixelSampler keyed(pixel_key, sample);
    const std::uint64_t key = HashKeys(pixel_key, static_cast<std::uint64_t>(sample));
    for (std::uint64_t d = 0; d < std::uint64_t{2} * kDimensionTableSize; ++d) {
      EXPECT_EQ(full.Bits(d), HashKeys(key, d)) << "sample " << sample << " dim " << d;
      EXPECT_EQ(full.NextBits(), keyed.NextBits()) << "sample " << sample << " dim " << d;
    }
  }
}

TEST(PixelSampler, KeysGiveDifferentStreams) {
  const auto first = [](std::uint64_t seed,
                        int camera,
                        std::int64_t pixel,
                        std::int64_t sample,
                        RandomPurpose purpose) {
    return PixelSampler(seed, camera, pixel, sample, purpose).NextBits();
  };
  const std::uint64_t base = first(1, 0, 10, 0, RandomPurpose::kPathTracing);
  EXPECT_NE(base, first(2, 0, 10, 0, RandomPurpose::kPathTracing));
  EXPECT_NE(base, first(1, 1, 10, 0, RandomPurpose::kPathTracing));
  EXPECT_NE(base, first(1, 0, 11, 0, RandomPurpose::kPathTracing));
  EXPECT_NE(base, first(1, 0, 10, 1, RandomPurpose::kPathTracing));
  EXPECT_NE(base, first(1, 0, 10, 0, RandomPurpose::kSensorNoise));
  // Swapping two keys changes the stream.
  EXPECT_NE(first(1, 0, 2, 3, RandomPurpose::kPathTracing),
            first(1, 0, 3, 2, RandomPurpose::kPathTracing));
}

TEST(PixelSampler, UniformsAreUniform) {
  // 16 bins over 160 000 draws from many pixels: each bin within 3 % of 10 000 (σ ≈ 1 %).
  std::vector<int> bins(16, 0);
  double sum = 0.0;
  for (int p = 0; p < 40000; ++p) {
    PixelSampler sampler(3, 0, p, 0);
    for (int d = 0; d < 4; ++d) {
      const float u = sampler.Next1D();
      ASSERT_GE(u, 0.0f);
      ASSERT_LT(u, 1.0f);
      sum += u;
      ++bins[static_cast<int>(u * 16)];
    }
  }
  for (const int count : bins) EXPECT_NEAR(count, 10000, 300);
  EXPECT_NEAR(sum / 160000.0, 0.5, 0.003);
}

}  // namespace
}  // namespace palletlab::sim
