// The safetensors container (https://github.com/huggingface/safetensors), the PyTorch ecosystem's
// weight-exchange format:
//   [8 bytes] N, the header length, unsigned little-endian
//   [N bytes] JSON object, UTF-8, may be padded with trailing spaces:
//             {"__metadata__": {"key": "value", ...},        (optional, string -> string)
//              "<tensor name>": {"dtype": "F32", "shape": [d0, d1, ...],
//                                "data_offsets": [begin, end]}, ...}
//   [rest]    the data region; [begin, end) are relative to its first byte, little-endian values.
//
// Reading is strict, as the official reader is: the tensors must tile the data region exactly (no
// gaps, no overlaps, nothing after the last one). Values are held as float32: F32 is read as is;
// F64, F16 and BF16 (which PyTorch/SB3 users may save) are converted to float32 on read (F16/BF16
// exactly, F64 rounded to nearest, beyond float range to +-inf). Other dtypes (integers but I8,
// BOOL, F8) are refused with a message naming the tensor and dtype. Every problem is a
// ModelFileError; no input makes the reader crash or read out of bounds.
//
// Writing is deterministic and matches the official writer byte for byte (for float32 tensors;
// the official writer leaves the order of metadata keys unspecified, ours sorts them): compact
// JSON with "__metadata__" first, then the tensors sorted by name with keys in the order
// dtype, shape, data_offsets; header padded with spaces to a multiple of 8 bytes so the data
// region starts 8-byte aligned; the tensors' float32 data packed in the same name order.
//
// I8 (int8, two's complement) is read too, for the weights of a quantized policy
// (policy_model.hpp); its values are held as the floats they equal, and a tensor whose stored_dtype
// is "I8" is written as I8 (its values must be integers in [-128, 127]); every other tensor is
// written as F32.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "evade/model_file/model_file_error.hpp"

namespace evade {

// Limits that keep a hostile file from exhausting memory or time (a policy has about 10 tensors).
constexpr uint64_t kMaxSafetensorsHeaderBytes = 100'000'000;  // the official reader's limit
constexpr uint64_t kMaxModelFileBytes = uint64_t{1} << 30;    // read_safetensors refuses larger
constexpr size_t kMaxSafetensorsTensors = 10'000;
constexpr size_t kMaxTensorRank = 8;
constexpr int kMaxHeaderJsonDepth = 8;                // a valid header nests 3 deep
constexpr uint64_t kMaxHeaderJsonValues = 1'000'000;  // about 10 per tensor or metadata entry

struct Tensor {
  std::string name;
  std::vector<int64_t> shape;  // empty for a scalar
  std::vector<float> values;   // row-major, product(shape) values
  // Where the tensor came from: the dtype names it in messages and, if "I8", makes serialization
  // write I8 (any other dtype is written as F32).
  std::string stored_dtype = "F32";  // dtype in the file it was parsed from
  uint64_t file_offset = 0;          // file offset of its first data byte; 0 if built in memory
};

struct SafetensorsFile {
  std::map<std::string, std::string> metadata;  // "__metadata__"; omitted from the file if empty
  std::vector<Tensor> tensors;                  // parse_safetensors returns them sorted by name

  // The tensor called name, or nullptr.
  const Tensor* find(const std::string& name) const;
};

// Parses and validates a whole file image. source_name is used in error messages only.
SafetensorsFile parse_safetensors(const uint8_t* data, size_t size, const std::string& source_name);
// Reads path (at most kMaxModelFileBytes) and parses it.
SafetensorsFile read_safetensors(const std::string& path);

// The file image described above. Throws ModelFileError if the tensors are inconsistent
// (shape vs value count, negative dims, empty or duplicate names, invalid UTF-8).
std::vector<uint8_t> serialize_safetensors(const SafetensorsFile& file);
// The data region alone: every tensor's values as float32 little-endian (I8 tensors: one byte
// each), tensors in ascending bytewise name order, nothing in between. It is what content hashes
// are computed over.
std::vector<uint8_t> serialize_tensor_data(const std::vector<Tensor>& tensors);
// Serializes, writes a temporary file in path's directory, fsyncs it, renames it over path and
// fsyncs the directory: readers see the old file or the complete new one, never a partial file.
void write_safetensors_atomic(const std::string& path, const SafetensorsFile& file);

// True if shape has no negative dimension and exactly count elements (no overflow on any shape).
bool shape_holds(const std::vector<int64_t>& shape, uint64_t count);

// Bytes per element of a safetensors dtype name ("F32" -> 4), 0 if the name is unknown.
size_t safetensors_dtype_size(const std::string& dtype);

}  // namespace evade
