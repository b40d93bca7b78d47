// Exact C++17 float literals: hexfloat text that every compiler parses back to the same bits.
#pragma once

#include <cstdint>
#include <string>

#include "evade/runtime/float_bits.hpp"  // float_bits, float_from_bits

namespace evade {

// "0x1.921fb6p+1f", "-0x1p-3f", "0x0p+0f", "-0x0p+0f"; subnormals normalised ("0x1.8p-140f").
// Only for finite values (throws std::invalid_argument for NaN and Inf).
std::string hexfloat_literal(float value);

// "0x3f800000u": a float's bits as an unsigned literal (golden data, NaN included).
std::string bits_literal(float value);

}  // namespace evade
