// Rng: the one random source of the host side. Seeded, platform-independent bit streams.
//
// The engine is SplitMix64 (runtime/splitmix64.hpp): tiny state, good statistics; streams are
// derived from (seed, stream id) by hashing, so episode k's randomness never depends on which
// thread ran it or what ran before. Distributions are written out here, because the standard
// library's distributions are implementation-defined.
#pragma once

#include <cmath>
#include <cstdint>

#include "evade/runtime/splitmix64.hpp"

namespace evade {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  // Independent stream for (seed, id): e.g. (evaluation seed, episode index).
  static Rng stream(uint64_t seed, uint64_t id) {
    Rng r(seed ^ (0x9E3779B97F4A7C15ull * (id + 1)));
    r.next_u64();
    return Rng(r.next_u64() ^ id);
  }

  uint64_t next_u64() { return engine_.next(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return engine_.unit(); }
  double uniform(double lo, double hi) { return engine_.uniform(lo, hi); }
  // Uniform integer in [0, n).
  uint64_t below(uint64_t n) { return static_cast<uint64_t>(uniform() * static_cast<double>(n)); }
  // Standard normal (Box-Muller, both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  double normal(double mean, double std) { return mean + std * normal(); }

 private:
  SplitMix64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace evade
