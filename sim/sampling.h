// Deterministic random numbers for the renderer and the sensor (DESIGN §2 "Randomness"): every
// number is a pure function of (seed, camera index, pixel, sample, dimension), computed by a
// counter-based hash, so an image is bit-identical for any thread count and tile order. No state
// is shared between pixels; a PixelSampler is a few integers on the stack.
#pragma once

#include <cstdint>

namespace palletlab::sim {

// The 64-bit finaliser of SplitMix64 (Steele, Lea, Flood 2014): a bijection on 64-bit words with
// full avalanche. Hand-written because it is three lines and must be inlined in the inner loop.
constexpr std::uint64_t MixBits(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Hash of an ordered list of keys: each key is folded in with a distinct odd constant and the
// finaliser, so (a, b) and (b, a) differ.
constexpr std::uint64_t HashKeys(std::uint64_t a, std::uint64_t b) {
  return MixBits(a ^ MixBits(b + 0x9E3779B97F4A7C15ull));
}

// Purpose tags, so that the path tracer's and the sensor's streams of one pixel never overlap.
// kStratification: the per-pixel permutations that spread a pixel's samples over strata.
enum class RandomPurpose : std::uint64_t {
  kPathTracing = 1,
  kSensorNoise = 2,
  kStratification = 3
};

// MixBits(d + golden ratio), the dimension half of HashKeys(key, d), for the first dimensions:
// a pixel sample draws a few dozen numbers, and a table lookup halves the hashing per number
// (the numbers are the same as without the table).
inline constexpr int kDimensionTableSize = 64;
struct DimensionTable {
  std::uint64_t mixed[kDimensionTableSize];
};
constexpr DimensionTable MakeDimensionTable() {
  DimensionTable table{};
  for (int d = 0; d < kDimensionTableSize; ++d)
    table.mixed[d] = MixBits(static_cast<std::uint64_t>(d) + 0x9E3779B97F4A7C15ull);
  return table;
}
inline constexpr DimensionTable kDimensionTable = MakeDimensionTable();

// The key of one pixel's streams: the part of a PixelSampler's key that does not depend on the
// sample, so that a pixel's samples need one hash each instead of four.
constexpr std::uint64_t PixelStreamKey(std::uint64_t seed,
                                       int camera_index,
                                       std::int64_t pixel_index,
                                       RandomPurpose purpose) {
  return HashKeys(HashKeys(HashKeys(seed, static_cast<std::uint64_t>(purpose)),
                           static_cast<std::uint64_t>(camera_index)),
                  static_cast<std::uint64_t>(pixel_index));
}

// The stream of uniform numbers of one (pixel, sample) pair. Next*() advance the dimension; the
// value of dimension d depends only on the key and d, never on what other pixels have drawn.
class PixelSampler {
 public:
  PixelSampler(std::uint64_t seed,
               int camera_index,
               std::int64_t pixel_index,
               std::int64_t sample_index,
               RandomPurpose purpose = RandomPurpose::kPathTracing)
      : PixelSampler(PixelStreamKey(seed, camera_index, pixel_index, purpose), sample_index) {}
  // The same stream from the pixel's PixelStreamKey(seed, camera_index, pixel_index, purpose).
  PixelSampler(std::uint64_t pixel_key, std::int64_t sample_index)
      : key_(HashKeys(pixel_key, static_cast<std::uint64_t>(sample_index))) {}

  // The raw 64-bit word of dimension `dimension` (does not advance): HashKeys(key, dimension).
  std::uint64_t Bits(std::uint64_t dimension) const {
    return dimension < kDimensionTableSize ? MixBits(key_ ^ kDimensionTable.mixed[dimension])
                                           : HashKeys(key_, dimension);
  }

  // Next 64-bit word.
  std::uint64_t NextBits() { return Bits(dimension_++); }

  // Next uniform float in [0, 1): the top 24 bits, so 1 is never returned.
  float Next1D() { return static_cast<float>(NextBits() >> 40) * 0x1.0p-24f; }

  // Next uniform double in [0, 1) from the top 53 bits.
  double NextDouble() { return static_cast<double>(NextBits() >> 11) * 0x1.0p-53; }

  std::uint64_t Dimension() const { return dimension_; }

  // UniformRandomBitGenerator interface, so std:: distributions can draw from the stream.
  using result_type = std::uint64_t;
  // NOLINTBEGIN(readability-identifier-naming): the standard requires these names.
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  // NOLINTEND(readability-identifier-naming)
  result_type operator()() { return NextBits(); }

 private:
  std::uint64_t key_;
  std::uint64_t dimension_ = 0;
};

}  // namespace palletlab::sim
