// Safetensors dtypes: the names the format defines, their sizes, and the decoding of the ones a
// policy may be stored in (F32, F64/F16/BF16 converted to float32, and I8 for the int8 weights of
// a quantized model: every int8 value is exactly a float).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace evade {

// How decode_as_float() reads a dtype; kNotReadable for dtypes a policy cannot be stored in.
enum class FloatDecoding { kNotReadable, kF32, kF64, kF16, kBF16, kI8 };

struct DtypeInfo {
  const char* name;
  size_t bytes;
  FloatDecoding decoding;
};

// The dtype called name, or nullptr if safetensors defines no such dtype.
const DtypeInfo* find_dtype(const std::string& name);

// "F32, F64, F16, BF16, I8": the dtypes a model file may use, for messages.
const char* readable_dtype_names();

// Decodes one little-endian element of a readable dtype (decoding != kNotReadable) at bytes[0,
// info.bytes) to float32.
float decode_as_float(const DtypeInfo& info, const uint8_t* bytes);

}  // namespace evade
