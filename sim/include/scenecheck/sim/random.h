#pragma once
// Deterministic random streams. Every random draw of the simulator comes from a stream
// seeded by (scene seed, index, purpose) (docs/architecture.md, "Conventions"): a frame's
// noise, a camera view or a generated layout is the same whichever process, shard or
// order produces it. There is no global generator.

#include <cmath>
#include <cstdint>
#include <vector>

namespace scenecheck::sim {

/// What a stream is drawn for. The values are part of the output's definition: changing
/// one changes every dataset generated with it, so only append.
enum class RandomPurpose : std::uint64_t {
  kDepthNoise = 1,   ///< per frame: axial noise, lateral jitter
  kColourNoise = 2,  ///< per frame: per-pixel colour noise
  kCameraView = 3,   ///< per frame: the viewpoint `scenecheck gen` draws
  kSceneLayout = 4,  ///< per generated scene: objects, towers, pairs
  kLight = 5,        ///< per generated scene: illumination
  kDepthHoles = 6,   ///< per frame: where a depth_holes fault drops the readings
  kHuntEvents = 7,   ///< per hunted scene: the steps drawn before its last look
  kSurfaces = 8,     ///< per scene: the textures of its table, floor, walls and prints
};

/// SplitMix64's output function: a bijective 64-bit mix with full avalanche.
inline std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The seed of the stream for (scene seed, index, purpose); index is a frame index or a
/// scene index depending on the purpose. Distinct triples give unrelated streams.
inline std::uint64_t SeedFor(std::uint64_t scene_seed, std::int64_t index, RandomPurpose purpose) {
  std::uint64_t h = Mix64(scene_seed);
  h = Mix64(h ^ static_cast<std::uint64_t>(index));
  return Mix64(h ^ static_cast<std::uint64_t>(purpose));
}

/// A small, fast generator (SplitMix64 sequence). Copyable value; not thread-safe.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}

  /// Next 64 uniformly distributed bits.
  std::uint64_t Next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [lo, hi] (inclusive); lo <= hi.
  int UniformInt(int lo, int hi) {
    const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo + 1);
    return lo + static_cast<int>(Next() % span);  // bias < 2^-32 for spans this small
  }
  /// Standard normal (Box-Muller on the basic operations, for non-hot paths).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

/// Standard normal quantiles at (k + 0.5) / 2^bits, k = 0 .. 2^bits - 1: indexing it with
/// `bits` random bits draws a normal variate with one table load, so per-pixel noise
/// costs no transcendental function. 12 bits (16 KB, stays in L1 cache): truncated at
/// 3.5 sigma, variance 0.997. Built once per owner (a sensor model), never a global.
class NormalTable {
 public:
  /// Throws std::invalid_argument unless 4 <= bits <= 20.
  explicit NormalTable(int bits = 12);
  int bits() const { return bits_; }
  std::uint32_t mask() const { return mask_; }
  /// The quantile for the low `bits` bits of r.
  float operator[](std::uint64_t r) const { return values_[r & mask_]; }
  /// The 2^bits quantiles, for loops that index them directly.
  const float* data() const { return values_.data(); }

 private:
  int bits_;
  std::uint32_t mask_;
  std::vector<float> values_;
};

}  // namespace scenecheck::sim
