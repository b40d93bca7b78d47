// Per-output-channel symmetric int8 quantization of a float policy (evade-model quantize; the file
// representation is in policy_model.hpp, the arithmetic in docs/arithmetic.md "int8 weights").
// For every row j (output) of latent_pi.*.weight and mu.weight:
//   scale[j] = max_i |W[j][i]| / 127          (float division, rounded once)
//   q[j][i]  = round_half_even(W[j][i] / scale[j]), clamped to [-127, 127]   (in double)
// and a row of zeros gets scale 1 and q = 0. The result's float weights are the effective ones,
// policy_dequantize(q, scale[j]). Biases, log_std and obs_rms are kept as they are. No activations
// are needed (weights only, no calibration data).
#pragma once

#include "evade/model_file/policy_model.hpp"

namespace evade {

// Throws std::invalid_argument (naming the tensor and row) for a model that is already quantized,
// a row whose scale would underflow to zero or one whose effective weights would overflow.
PolicyModel quantize_policy(const PolicyModel& model);

}  // namespace evade
