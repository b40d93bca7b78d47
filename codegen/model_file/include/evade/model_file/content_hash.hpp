// The content hash of a model file: "sha256:" + 64 lowercase hex digits of SHA-256 over
// serialize_tensor_data(tensors), i.e. over exactly the bytes of the data region this library
// writes: every tensor's values as float32 little-endian, tensors in ascending bytewise name order,
// no padding. It covers all tensors (weights, biases, log_std, obs_rms) but not the header: names,
// shapes and metadata are checked by the reader instead. In Python:
//   hashlib.sha256(b"".join(sd[k].float().numpy().astype("<f4").tobytes() for k in sorted(sd)))
// Tensors read as F64/F16/BF16 are hashed after their conversion to float32.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "evade/model_file/safetensors.hpp"

namespace evade {

constexpr const char* kContentHashPrefix = "sha256:";

// "sha256:<hex>" of serialize_tensor_data(tensors).
std::string tensor_content_hash(const std::vector<Tensor>& tensors);

// Lowercase hex SHA-256 of [data, data + size).
std::string sha256_hex(const uint8_t* data, size_t size);

}  // namespace evade
