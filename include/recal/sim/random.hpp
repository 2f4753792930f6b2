#pragma once
// Counter-based random numbers for the simulator.
//
// Every random value is a pure function of (seed, stream, counter): a pixel's noise is hashed from the scenario
// seed, the frame's key and the pixel index, so images do not depend on the number of threads or the order in
// which pixels are visited, and do not depend on the standard library's distributions (which differ between
// implementations). The mixer is the SplitMix64 finaliser (Steele, Lea and Flood 2014), whose output passes
// BigCrush when fed a counter.

#include <cmath>
#include <cstdint>

namespace recal::sim {

/// SplitMix64 finaliser: a bijective 64-bit mixer.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Hash of several keys; order matters.
constexpr std::uint64_t hash_keys(std::uint64_t a, std::uint64_t b) { return mix64(mix64(a) ^ (b + 0x632be59bd9b4e019ULL)); }
constexpr std::uint64_t hash_keys(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return hash_keys(hash_keys(a, b), c);
}
constexpr std::uint64_t hash_keys(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  return hash_keys(hash_keys(a, b, c), d);
}

/// Uniform in [0, 1) from the top 53 bits of a hash.
constexpr double to_unit(std::uint64_t h) { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); }

/// A short deterministic stream of random numbers identified by a key (e.g. hash_keys(seed, frame, pixel)).
/// Cheap to construct; not thread-shared (make one per pixel or per task).
class RandomStream {
 public:
  constexpr explicit RandomStream(std::uint64_t key) : key_(mix64(key)) {}
  /// A stream whose key is already well mixed (e.g. the output of hash_keys): skips one mixing round, for the
  /// per-pixel streams of the renderer.
  static constexpr RandomStream from_mixed(std::uint64_t mixed_key) {
    RandomStream r(0);
    r.key_ = mixed_key;
    return r;
  }

  constexpr std::uint64_t next_u64() { return mix64(key_ + 0x9e3779b97f4a7c15ULL * ++counter_); }
  /// Uniform in [0, 1).
  constexpr double uniform() { return to_unit(next_u64()); }
  /// Uniform in [lo, hi).
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0.
  constexpr std::uint64_t below(std::uint64_t n) { return next_u64() % n; }
  /// Standard normal by the Box–Muller transform (the cosine branch of a fresh pair).
  double gaussian() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  /// Two independent standard normals by Marsaglia's polar method (Marsaglia and Bray 1964): no trigonometry,
  /// one logarithm per pair; the rejection loop consumes a deterministic number of draws for a given key.
  void gaussian_pair(double& a, double& b) {
    for (;;) {
      const double x = 2.0 * uniform() - 1.0, y = 2.0 * uniform() - 1.0;
      const double s = x * x + y * y;
      if (s >= 1.0 || s == 0.0) continue;
      const double f = std::sqrt(-2.0 * std::log(s) / s);
      a = x * f;
      b = y * f;
      return;
    }
  }

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

}  // namespace recal::sim
