// Reproducible randomness for dataset generation (DESIGN §2): every random choice of a generated
// frame comes from a stream keyed by (dataset seed, frame index, purpose tag), so frame k is the
// same whether it is generated alone, in a shard or in a full run, in any order or thread count.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

namespace palletlab::scenes {

// 64-bit key of the stream (seed, frame_index, purpose): splitmix64 finalisers chained over the
// seed, the frame index and an FNV-1a hash of the purpose tag. Stable across platforms.
std::uint64_t FrameStreamKey(std::uint64_t seed, int frame_index, std::string_view purpose);

// A generator seeded with FrameStreamKey(seed, frame_index, purpose). Each purpose ("layout",
// "part_choice", ...) has its own stream, so adding draws for one purpose leaves the others alone.
std::mt19937_64 FrameRandom(std::uint64_t seed, int frame_index, std::string_view purpose);

// Draws below use the raw 64-bit output of std::mt19937_64 (whose sequence the standard fixes)
// rather than std::uniform_*_distribution (whose algorithms are implementation-defined), so the
// values are the same with every standard library.

// Uniform in [lo, hi), 53-bit resolution.
double UniformReal(std::mt19937_64& random, double lo, double hi);
// Uniform in {0, ..., count − 1}; count > 0 (Lemire's multiply-shift with rejection, unbiased).
int UniformIndex(std::mt19937_64& random, int count);
// Uniform in {lo, ..., hi}; lo <= hi.
int UniformInt(std::mt19937_64& random, int lo, int hi);
// Index i with probability weights[i] / Σ weights; weights non-negative with a positive sum.
int WeightedIndex(std::mt19937_64& random, const std::vector<double>& weights);

}  // namespace palletlab::scenes
