#include "scenes/frame_random.h"

#include <stdexcept>

namespace palletlab::scenes {
namespace {

// splitmix64's output function (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t Fnv1a(std::string_view text) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

}  // namespace

std::uint64_t FrameStreamKey(std::uint64_t seed, int frame_index, std::string_view purpose) {
  std::uint64_t key = Mix(seed);
  key = Mix(key ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(frame_index)));
  return Mix(key ^ Fnv1a(purpose));
}

std::mt19937_64 FrameRandom(std::uint64_t seed, int frame_index, std::string_view purpose) {
  return std::mt19937_64(FrameStreamKey(seed, frame_index, purpose));
}

double UniformReal(std::mt19937_64& random, double lo, double hi) {
  const double unit = static_cast<double>(random() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * unit;
}

int UniformIndex(std::mt19937_64& random, int count) {
  if (count <= 0) throw std::invalid_argument("UniformIndex: count must be positive");
  const auto range = static_cast<std::uint64_t>(count);
  // Multiply-shift on the top 32 bits; reject the few values that would bias low indices.
  const std::uint64_t threshold = (std::uint64_t{1} << 32) % range;
  while (true) {
    const std::uint64_t x = random() >> 32;
    const std::uint64_t product = x * range;
    if ((product & 0xffffffffULL) >= threshold) return static_cast<int>(product >> 32);
  }
}

int UniformInt(std::mt19937_64& random, int lo, int hi) {
  if (lo > hi) throw std::invalid_argument("UniformInt: lo must not exceed hi");
  return lo + UniformIndex(random, hi - lo + 1);
}

int WeightedIndex(std::mt19937_64& random, const std::vector<double>& weights) {
  double total = 0.0;
  for (const double w : weights) {
    if (!(w >= 0.0)) throw std::invalid_argument("WeightedIndex: weights must be non-negative");
    total += w;
  }
  if (!(total > 0.0))
    throw std::invalid_argument("WeightedIndex: weights must have a positive sum");
  const double target = UniformReal(random, 0.0, total);
  double sum = 0.0;
  for (size_t i = 0; i < weights.size(); ++i) {
    sum += weights[i];
    if (target < sum) return static_cast<int>(i);
  }
  // Rounding can leave target == total: the last index with a positive weight.
  for (size_t i = weights.size(); i-- > 0;) {
    if (weights[i] > 0.0) return static_cast<int>(i);
  }
  return 0;
}

}  // namespace palletlab::scenes
