// Bf16Matmul: the SAC update's matrix products with bfloat16 inputs (TrainConfig::
// update_precision "bf16", docs/sac.md "bf16 products").
//
// C = op(A) op(B) for column-major fp32 matrices: A and B are rounded to bfloat16 (round to
// nearest even) and multiplied by oneDNN with fp32 sums and an fp32 result; oneDNN picks its
// kernel by the CPU's features (AVX512-BF16, AMX-BF16; an emulation or its reference kernel
// elsewhere). Everything else stays fp32: the weights the products read are rounded copies of
// the fp32 master weights, and gradients, Adam moments and the biases are fp32. One instance per
// network (Mlp): it owns its scratch, so it is not to be shared between threads. The same inputs
// give the same bits on the same CPU and oneDNN build (one thread per product, no atomics).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "evade/runtime/float_bits.hpp"

namespace evade::sac {

// True when the build has oneDNN (Debian's libdnnl-dev): the bf16 products exist.
bool bf16_matmul_built();

// True when this CPU multiplies bf16 natively (AVX512-BF16 or AMX-BF16): where bf16 products are
// faster than fp32; TrainConfig's "auto" chooses bf16 only then.
bool cpu_has_native_bf16();

// Round to nearest even, as oneDNN's own conversion (a NaN stays a quiet NaN).
inline uint16_t float_to_bf16(float x) {
  uint32_t u = float_bits(x);
  if ((u & 0x7fffffffu) > 0x7f800000u) return static_cast<uint16_t>((u >> 16) | 0x40u);
  u += 0x7fffu + ((u >> 16) & 1u);
  return static_cast<uint16_t>(u >> 16);
}

inline float bf16_to_float(uint16_t h) {
  return float_from_bits(static_cast<uint32_t>(h) << 16);
}

class Bf16Matmul {
 public:
  // Throws std::runtime_error when the build has no oneDNN.
  Bf16Matmul();
  ~Bf16Matmul();
  Bf16Matmul(const Bf16Matmul&) = delete;
  Bf16Matmul& operator=(const Bf16Matmul&) = delete;

  // c [m x n] = op(a) op(b), all column-major: op(a) is [m x k] (a stored [m x k], or [k x m]
  // when transpose_a), op(b) is [k x n] (b stored [k x n], or [n x k] when transpose_b). c must
  // not alias a or b. The first product of each shape creates its oneDNN primitive; later ones
  // reuse it and allocate nothing.
  void multiply(const float* a, bool transpose_a, const float* b, bool transpose_b, int m, int n,
                int k, float* c);

  // oneDNN's name for the kernel of the last product ("brg:avx512_core_bf16", ...).
  std::string kernel() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace evade::sac
