// int8 weights of a quantized policy (docs/arithmetic.md, "int8 weights"): each weight W[j][i]
// is stored as q[j][i] in [-127, 127] with one float scale per output j, and the network's weight
// is defined as float(q) * scale[j], one IEEE-754 binary32 multiply rounded to nearest even. The
// model reader computes these values once for the reference evaluator; the generated code of a
// quantized model stores q and scale and computes the same product in its kernel, so both run on
// the same float weights and the dense layers' arithmetic (strict or fma) is unchanged.
#pragma once

#include <cstdint>

#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

// Symmetric range: -128 is refused so that q and -q are both representable.
constexpr int kPolicyInt8Max = 127;

// The effective weight of q with its output's scale (exact conversion, one rounding).
inline float policy_dequantize(int8_t q, float scale) noexcept {
  return static_cast<float>(q) * scale;
}

}  // namespace evade
EVADE_STRICT_FP_END
