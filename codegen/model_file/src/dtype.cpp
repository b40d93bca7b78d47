#include "dtype.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "evade/runtime/float_bits.hpp"

namespace evade {
namespace {

// Every dtype of the safetensors specification; the float ones and I8 (quantized weights) can
// hold a policy.
constexpr FloatDecoding kNo = FloatDecoding::kNotReadable;
constexpr DtypeInfo kDtypes[] = {
    {"F32", 4, FloatDecoding::kF32},
    {"F64", 8, FloatDecoding::kF64},
    {"F16", 2, FloatDecoding::kF16},
    {"BF16", 2, FloatDecoding::kBF16},
    {"BOOL", 1, kNo},
    {"U8", 1, kNo},
    {"I8", 1, FloatDecoding::kI8},
    {"F8_E5M2", 1, kNo},
    {"F8_E4M3", 1, kNo},
    {"F8_E8M0", 1, kNo},
    {"I16", 2, kNo},
    {"U16", 2, kNo},
    {"I32", 4, kNo},
    {"U32", 4, kNo},
    {"I64", 8, kNo},
    {"U64", 8, kNo},
    {"C64", 8, kNo},
};

uint64_t load_le(const uint8_t* bytes, size_t count) {
  uint64_t value = 0;
  for (size_t i = 0; i < count; ++i) value |= uint64_t{bytes[i]} << (8 * i);
  return value;
}

// IEEE half -> float is exact: every half value is a float value.
float half_to_float(uint16_t half) {
  const uint32_t sign = uint32_t{half & 0x8000u} << 16;
  const uint32_t exponent = (half >> 10) & 0x1fu;
  const uint32_t mantissa = half & 0x3ffu;
  if (exponent == 0) {
    // Zero or subnormal: mantissa * 2^-24, exact in float.
    const float magnitude = static_cast<float>(mantissa) * 5.9604644775390625e-8f;
    return sign ? -magnitude : magnitude;
  }
  if (exponent == 0x1f) return float_from_bits(sign | 0x7f800000u | (mantissa << 13));
  return float_from_bits(sign | ((exponent + 112) << 23) | (mantissa << 13));
}

// double -> float, round to nearest even; values past the float range become +-inf explicitly
// (a plain cast of an out-of-range double is undefined behaviour in C++).
float double_to_float(double value) {
  if (std::isnan(value)) return std::numeric_limits<float>::quiet_NaN();
  // FLT_MAX + half an ulp: from here on, round-to-nearest gives infinity.
  constexpr double kOverflow = 0x1.ffffffp127;
  if (std::fabs(value) >= kOverflow)
    return value > 0 ? std::numeric_limits<float>::infinity()
                     : -std::numeric_limits<float>::infinity();
  return static_cast<float>(value);
}

}  // namespace

const DtypeInfo* find_dtype(const std::string& name) {
  for (const DtypeInfo& info : kDtypes)
    if (name == info.name) return &info;
  return nullptr;
}

const char* readable_dtype_names() {
  return "F32, F64, F16, BF16, I8";
}

float decode_as_float(const DtypeInfo& info, const uint8_t* bytes) {
  const uint64_t raw = load_le(bytes, info.bytes);
  switch (info.decoding) {
    case FloatDecoding::kF32:
      return float_from_bits(static_cast<uint32_t>(raw));
    case FloatDecoding::kF64: {
      double value;
      std::memcpy(&value, &raw, sizeof(value));
      return double_to_float(value);
    }
    case FloatDecoding::kF16:
      return half_to_float(static_cast<uint16_t>(raw));
    case FloatDecoding::kBF16:  // the upper half of a float32
      return float_from_bits(static_cast<uint32_t>(raw) << 16);
    case FloatDecoding::kI8:  // two's complement, exact in float
      return static_cast<float>(static_cast<int8_t>(static_cast<uint8_t>(raw)));
    case FloatDecoding::kNotReadable:
      break;
  }
  return std::numeric_limits<float>::quiet_NaN();
}

}  // namespace evade
