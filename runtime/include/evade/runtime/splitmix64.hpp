// SplitMix64 (Steele, Lea, Flood 2014): the one pseudo-random engine of the project. Tiny state,
// full period, and the same bits on every platform, so seeded data (golden vectors, random test
// models, training and evaluation episodes) is reproducible everywhere. Header-only, no heap.
#pragma once

#include <cstdint>

#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}

  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits; exact in double.
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi), in double.
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }

 private:
  uint64_t state_;
};

}  // namespace evade
EVADE_STRICT_FP_END
