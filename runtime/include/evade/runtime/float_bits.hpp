// A float's IEEE-754 binary32 bit pattern and back: how golden data and bit-exact checks compare
// values (NaN payloads and signed zeros included). memcpy is the defined way to type-pun in C++17.
#pragma once

#include <cstdint>
#include <cstring>

namespace evade {

inline uint32_t float_bits(float value) {
  uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

inline float float_from_bits(uint32_t bits) {
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

}  // namespace evade
