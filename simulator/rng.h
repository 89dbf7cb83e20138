// The simulator's random numbers: std::mt19937_64 (its output sequence is
// fixed by the standard) with the distributions written out here, because the
// standard library's distributions differ between implementations. The same
// seed therefore gives the same noise everywhere. Each noise source (odometry,
// scanner, fixes) draws from its own stream so adding scans does not shift the
// odometry noise.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "grammar/geometry.h"

namespace ilmr::sim {

// SplitMix64: derives independent stream seeds from one user seed.
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed = 1) : engine_(seed) {}
  // Stream `stream` of user seed `seed`.
  static Rng Stream(uint64_t seed, uint64_t stream) {
    return Rng(SplitMix64(seed ^ SplitMix64(stream + 1)));
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal by Box–Muller; the second value of each pair is kept.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]: log is finite
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * kPi * u2);
    has_spare_ = true;
    return r * std::cos(2 * kPi * u2);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace ilmr::sim
