#include "evade/codegen/hexfloat.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace evade {

std::string hexfloat_literal(float value) {
  if (!std::isfinite(value))
    throw std::invalid_argument(
        "hexfloat_literal: " + std::string(std::isnan(value) ? "NaN" : "Inf") + " has no literal");
  const uint32_t bits = float_bits(value);
  const std::string sign = (bits >> 31) ? "-" : "";
  int exponent = static_cast<int>((bits >> 23) & 0xffu);
  uint32_t mantissa = bits & 0x7fffffu;
  if (exponent == 0 && mantissa == 0) return sign + "0x0p+0f";
  if (exponent == 0) {  // subnormal: shift the leading one into the implicit position
    exponent = 1;
    while ((mantissa & 0x800000u) == 0) {
      mantissa <<= 1;
      --exponent;
    }
    mantissa &= 0x7fffffu;
  }
  // 23 fraction bits -> 6 hex digits (the last one holds 3 bits), trailing zeros dropped.
  uint32_t fraction = mantissa << 1;
  int digits = 6;
  while (digits > 0 && (fraction & 0xfu) == 0) {
    fraction >>= 4;
    --digits;
  }
  char text[32];
  if (digits == 0)
    std::snprintf(text, sizeof text, "%s0x1p%+df", sign.c_str(), exponent - 127);
  else
    std::snprintf(text, sizeof text, "%s0x1.%0*xp%+df", sign.c_str(), digits,
                  static_cast<unsigned>(fraction), exponent - 127);
  return text;
}

std::string bits_literal(float value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08xu", static_cast<unsigned>(float_bits(value)));
  return text;
}

}  // namespace evade
