// Counter-based random numbers. A stream is identified by (key, trial,
// stream, index), so the draw for "attack at query 17 of trial 3" is the same
// for every compared method (common random numbers) and for any thread count.
// The kernel keys what the simulation draws and what it hands to plugins
// with different keys, and plugins' generators by step, never by frame
// (docs/detectors.md, "What a plugin can draw"): a generator is copyable and
// this layout is public, so a key a plugin could guess would tell it the truth.
#pragma once
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace advpr {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// xoshiro256** seeded through splitmix64. Own distributions (not <random>'s)
// keep results identical across standard libraries.
class Rng {
 public:
  using result_type = std::uint64_t;
  explicit Rng(std::uint64_t seed = 0) {
    for (auto& word : state_) word = seed = splitmix64(seed);
  }
  static Rng forEvent(std::uint64_t seed, std::uint64_t trial, std::uint64_t stream,
                      std::uint64_t index) {
    std::uint64_t h = splitmix64(seed);
    h = splitmix64(h ^ trial);
    h = splitmix64(h ^ (stream * 0x100000001B3ULL));
    h = splitmix64(h ^ index);
    return Rng(h);
  }
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n); n > 0. Rejection sampling: no modulo bias.
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = max() - max() % n;
    std::uint64_t x;
    do x = (*this)(); while (x >= limit);
    return x % n;
  }
  bool bernoulli(double p) { return uniform() < p; }
  // The first k of `v` become a uniform draw of k of its items without
  // replacement, in draw order (partial Fisher-Yates; k <= v.size()).
  template <typename T>
  void partialShuffle(std::vector<T>& v, std::size_t k) {
    for (std::size_t i = 0; i < k; ++i) std::swap(v[i], v[i + below(v.size() - i)]);
  }
  // Standard normal (Box-Muller, two uniforms per draw: the same on every platform).
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();  // u1 in (0, 1]
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t state_[4];
};

// Stream identifiers for Rng::forEvent: one table for the whole run, so no
// two stages ever draw from the same stream.
enum Stream : std::uint64_t {
  kStreamZones = 1,
  kStreamAttackDraw = 2,
  kStreamAttackContent = 3,
  kStreamDetector = 4,
  kStreamNavigator = 5,
  kStreamAblation = 6,
  kStreamOdometry = 7,
  kStreamCalibration = 8,
  kStreamBootstrap = 9,
  kStreamDefence = 10,  // random defences of the clean traverses (trial 0; reference frames offset by 2^32)
  kStreamMotion = 11,   // the robot's true motion: speed error (event 2^32), segment errors (per step)
  kStreamEvaluationOrder = 12,  // detector evaluation: the shuffled order examples are scored in
  kStreamProbe = 13,  // the deployed detector's generator when a detector-aware attack probes it (plugin key, by step)
  kStreamProbeDefence = 14,  // a random defence of a probed candidate (plugin key, by step and probe)
};

}  // namespace advpr
