#include "evade/model_file/safetensors.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <set>

#include "bounded_json.hpp"
#include "dtype.hpp"
#include "file_io.hpp"

namespace evade {
namespace {

using nlohmann::json;

constexpr uint64_t kHeaderLengthBytes = 8;
constexpr const char* kMetadataKey = "__metadata__";

std::string tensor_field(const std::string& name) {
  return "tensor " + quote_for_message(name);
}

// A tensor's header entry, checked against the data region but not yet decoded.
struct TensorEntry {
  std::string name;
  const DtypeInfo* dtype = nullptr;
  std::vector<int64_t> shape;
  uint64_t element_count = 0;
  uint64_t begin = 0;  // relative to the data region
  uint64_t end = 0;
};

// Reads the parts of a safetensors image; every refusal names the source and field.
class SafetensorsParser {
 public:
  SafetensorsParser(const uint8_t* data, size_t size, const std::string& source)
      : data_(data), size_(size), source_(source) {}

  SafetensorsFile parse() {
    read_header_length();
    const json header = parse_bounded_json(
        reinterpret_cast<const char*>(data_ + kHeaderLengthBytes),
        reinterpret_cast<const char*>(data_ + kHeaderLengthBytes + header_length_),
        kMaxHeaderJsonDepth, kMaxHeaderJsonValues, source_, "header", kHeaderLengthBytes);
    if (!header.is_object()) fail("header", "must be a JSON object", kHeaderLengthBytes);

    SafetensorsFile file;
    std::vector<TensorEntry> entries;
    for (const auto& [key, value] : header.items()) {
      if (key == kMetadataKey) {
        file.metadata = read_metadata(value);
      } else {
        if (entries.size() == kMaxSafetensorsTensors)
          fail("header", "more than " + std::to_string(kMaxSafetensorsTensors) + " tensors");
        entries.push_back(read_entry(key, value));
      }
    }
    check_data_tiling(entries);
    // header.items() iterates in key order, so the tensors come out sorted by name.
    for (const TensorEntry& entry : entries) file.tensors.push_back(decode(entry));
    return file;
  }

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& problem,
                         uint64_t offset = ModelFileError::kNoOffset) const {
    throw ModelFileError(source_, field, problem, offset);
  }

  uint64_t data_start() const { return kHeaderLengthBytes + header_length_; }

  void read_header_length() {
    if (size_ < kHeaderLengthBytes)
      fail("header length",
           "file is " + std::to_string(size_) +
               " bytes; a safetensors file starts with an 8-byte header length",
           0);
    for (uint64_t i = 0; i < kHeaderLengthBytes; ++i)
      header_length_ |= uint64_t{data_[i]} << (8 * i);
    const uint64_t available = size_ - kHeaderLengthBytes;
    if (header_length_ > kMaxSafetensorsHeaderBytes)
      fail("header length",
           std::to_string(header_length_) + " bytes exceeds the limit of " +
               std::to_string(kMaxSafetensorsHeaderBytes),
           0);
    if (header_length_ > available)
      fail("header length",
           std::to_string(header_length_) + " bytes, but only " + std::to_string(available) +
               " bytes follow it (truncated file?)",
           0);
    if (header_length_ < 2) fail("header length", "a header holds at least \"{}\"", 0);
    if (data_[kHeaderLengthBytes] != '{')
      fail("header", "must start with '{' (a JSON object)", kHeaderLengthBytes);
    // JSON text never holds a raw NUL, and nlohmann would take one for the end of the input.
    const void* nul = std::memchr(data_ + kHeaderLengthBytes, 0, header_length_);
    if (nul != nullptr)
      fail("header", "contains a NUL byte (pad the header with spaces)",
           static_cast<uint64_t>(static_cast<const uint8_t*>(nul) - data_));
  }

  std::map<std::string, std::string> read_metadata(const json& value) const {
    if (!value.is_object())
      fail(kMetadataKey, "must be a JSON object of strings, not " + std::string(value.type_name()));
    std::map<std::string, std::string> metadata;
    for (const auto& [key, item] : value.items()) {
      if (!item.is_string())
        fail(std::string(kMetadataKey) + " key " + quote_for_message(key),
             "value must be a string (store nested data as JSON text), not " +
                 std::string(item.type_name()));
      metadata.emplace(key, item.get<std::string>());
    }
    return metadata;
  }

  TensorEntry read_entry(const std::string& name, const json& value) const {
    const std::string field = tensor_field(name);
    if (name.empty()) fail(field, "tensor names must not be empty");
    if (!value.is_object())
      fail(field, "entry must be an object {\"dtype\", \"shape\", \"data_offsets\"}, not " +
                      std::string(value.type_name()));
    for (const auto& item : value.items())
      if (item.key() != "dtype" && item.key() != "shape" && item.key() != "data_offsets")
        fail(field, "unknown key " + quote_for_message(item.key()) +
                        " (expected dtype, shape, data_offsets)");
    TensorEntry entry;
    entry.name = name;
    entry.dtype = read_dtype(field, value);
    read_shape(field, value, &entry);
    read_offsets(field, value, &entry);
    return entry;
  }

  const DtypeInfo* read_dtype(const std::string& field, const json& value) const {
    const auto it = value.find("dtype");
    if (it == value.end()) fail(field, "missing \"dtype\"");
    if (!it->is_string()) fail(field, "\"dtype\" must be a string");
    const std::string& name = it->get_ref<const std::string&>();
    const DtypeInfo* dtype = find_dtype(name);
    if (dtype == nullptr)
      fail(field, "unknown dtype " + quote_for_message(name) + " (a model file uses " +
                      readable_dtype_names() + ")");
    if (dtype->decoding == FloatDecoding::kNotReadable)
      fail(field, "dtype " + quote_for_message(name) +
                      " cannot hold policy weights (a model file uses " + readable_dtype_names() +
                      "; F64, F16, BF16 are converted to F32, I8 holds quantized weights)");
    return dtype;
  }

  void read_shape(const std::string& field, const json& value, TensorEntry* entry) const {
    const auto it = value.find("shape");
    if (it == value.end()) fail(field, "missing \"shape\"");
    if (!it->is_array()) fail(field, "\"shape\" must be an array of sizes");
    if (it->size() > kMaxTensorRank)
      fail(field, "\"shape\" has rank " + std::to_string(it->size()) + ", more than the limit " +
                      std::to_string(kMaxTensorRank));
    uint64_t count = 1;
    for (const json& dim : *it) {
      if (!dim.is_number_unsigned())
        fail(field, "\"shape\" entries must be non-negative integers, got " + printable(dim));
      const uint64_t size = dim.get<uint64_t>();
      // The values must fit in the data region, so anything larger is an overflow or a lie.
      if (size > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) ||
          (size != 0 && count > std::numeric_limits<uint64_t>::max() / size))
        fail(field, "\"shape\" element count overflows 64 bits");
      count *= size;
      entry->shape.push_back(static_cast<int64_t>(size));
    }
    if (count > std::numeric_limits<uint64_t>::max() / entry->dtype->bytes)
      fail(field, "\"shape\" byte size overflows 64 bits");
    entry->element_count = count;
  }

  void read_offsets(const std::string& field, const json& value, TensorEntry* entry) const {
    const auto it = value.find("data_offsets");
    if (it == value.end()) fail(field, "missing \"data_offsets\"");
    if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number_unsigned() ||
        !(*it)[1].is_number_unsigned())
      fail(field, "\"data_offsets\" must be [begin, end], two non-negative integers");
    entry->begin = (*it)[0].get<uint64_t>();
    entry->end = (*it)[1].get<uint64_t>();
    const uint64_t data_size = size_ - data_start();
    const std::string range =
        "[" + std::to_string(entry->begin) + ", " + std::to_string(entry->end) + ")";
    if (entry->begin > entry->end) fail(field, "\"data_offsets\" " + range + " has begin > end");
    if (entry->end > data_size)
      fail(field,
           "\"data_offsets\" " + range + " end past the " + std::to_string(data_size) +
               "-byte data region (truncated file?)",
           data_start() + std::min(entry->begin, data_size));
    const uint64_t expected = entry->element_count * entry->dtype->bytes;
    if (entry->end - entry->begin != expected)
      fail(field,
           "\"data_offsets\" " + range + " span " + std::to_string(entry->end - entry->begin) +
               " bytes, but shape " + shape_text(entry->shape) + " of " + entry->dtype->name +
               " needs " + std::to_string(expected),
           data_start() + entry->begin);
  }

  // The tensors must cover the data region exactly once, as the official reader demands.
  void check_data_tiling(std::vector<TensorEntry> entries) const {
    std::sort(entries.begin(), entries.end(), [](const TensorEntry& a, const TensorEntry& b) {
      return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
    });
    uint64_t covered = 0;
    const TensorEntry* previous = nullptr;
    for (const TensorEntry& entry : entries) {
      if (entry.begin < covered)
        fail(tensor_field(entry.name),
             "data overlaps " + tensor_field(previous->name) + " (bytes " +
                 std::to_string(entry.begin) + " to " + std::to_string(covered) +
                 " of the data region)",
             data_start() + entry.begin);
      if (entry.begin > covered)
        fail(tensor_field(entry.name),
             "bytes " + std::to_string(covered) + " to " + std::to_string(entry.begin) +
                 " of the data region before it belong to no tensor",
             data_start() + covered);
      covered = entry.end;
      previous = &entry;
    }
    const uint64_t data_size = size_ - data_start();
    if (covered != data_size)
      fail("data region",
           std::to_string(data_size - covered) + " bytes after the last tensor belong to no tensor",
           data_start() + covered);
  }

  Tensor decode(const TensorEntry& entry) const {
    Tensor tensor;
    tensor.name = entry.name;
    tensor.shape = entry.shape;
    tensor.stored_dtype = entry.dtype->name;
    tensor.file_offset = data_start() + entry.begin;
    tensor.values.resize(static_cast<size_t>(entry.element_count));
    const uint8_t* bytes = data_ + tensor.file_offset;
    for (size_t i = 0; i < tensor.values.size(); ++i)
      tensor.values[i] = decode_as_float(*entry.dtype, bytes + i * entry.dtype->bytes);
    return tensor;
  }

  static std::string printable(const json& value) {
    // Only scalars are shown; a nested value could be huge.
    if (value.is_structured()) return std::string("a JSON ") + value.type_name();
    return quote_for_message(value.dump(), 40);
  }

  static std::string shape_text(const std::vector<int64_t>& shape) {
    std::string text = "[";
    for (size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
    return text + "]";
  }

  const uint8_t* data_;
  size_t size_;
  const std::string& source_;
  uint64_t header_length_ = 0;
};

// JSON text of a string, escaped as serde_json (the official writer) escapes it.
std::string json_string(const std::string& text, const std::string& field) {
  try {
    return json(text).dump();
  } catch (const json::exception&) {
    throw ModelFileError("serialize_safetensors", field, "is not valid UTF-8");
  }
}

}  // namespace

bool shape_holds(const std::vector<int64_t>& shape, uint64_t count) {
  bool has_zero = false;
  for (const int64_t dim : shape) {
    if (dim < 0) return false;
    has_zero = has_zero || dim == 0;
  }
  if (has_zero) return count == 0;
  uint64_t product = 1;
  for (const int64_t dim : shape) {
    const auto size = static_cast<uint64_t>(dim);
    if (product > count / size) return false;  // product * size > count, or would overflow
    product *= size;
  }
  return product == count;
}

namespace {

// Tensors parsed from I8 (or built as I8: quantized weights) are written as I8, all others F32.
bool is_int8(const Tensor& tensor) {
  return tensor.stored_dtype == "I8";
}
size_t written_bytes(const Tensor& tensor) {
  return is_int8(tensor) ? 1 : 4;
}

// The tensors in file order (by name), after checking they can be written.
std::vector<const Tensor*> checked_in_file_order(const std::vector<Tensor>& tensors) {
  std::vector<const Tensor*> ordered;
  for (const Tensor& tensor : tensors) ordered.push_back(&tensor);
  std::sort(ordered.begin(), ordered.end(),
            [](const Tensor* a, const Tensor* b) { return a->name < b->name; });
  for (size_t i = 0; i < ordered.size(); ++i) {
    const Tensor& tensor = *ordered[i];
    const std::string field = tensor_field(tensor.name);
    if (tensor.name.empty() || tensor.name == kMetadataKey)
      throw ModelFileError("serialize_safetensors", field, "is not a valid tensor name");
    if (i > 0 && ordered[i - 1]->name == tensor.name)
      throw ModelFileError("serialize_safetensors", field, "appears twice");
    if (tensor.shape.size() > kMaxTensorRank)
      throw ModelFileError("serialize_safetensors", field, "rank above the limit");
    if (!shape_holds(tensor.shape, tensor.values.size()))
      throw ModelFileError("serialize_safetensors", field,
                           "shape has negative dimensions or does not match its " +
                               std::to_string(tensor.values.size()) + " values");
    if (is_int8(tensor))
      for (size_t k = 0; k < tensor.values.size(); ++k) {
        const float value = tensor.values[k];
        if (!(value >= -128.0f && value <= 127.0f &&
              value == static_cast<float>(static_cast<int>(value))))
          throw ModelFileError("serialize_safetensors", field,
                               "element " + std::to_string(k) +
                                   " of an I8 tensor is not an "
                                   "integer in [-128, 127]");
      }
  }
  return ordered;
}

void append_le32(uint32_t bits, std::vector<uint8_t>* out) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(bits >> (8 * i)));
}

void append_tensor_data(const std::vector<const Tensor*>& ordered, std::vector<uint8_t>* out) {
  for (const Tensor* tensor : ordered) {
    if (is_int8(*tensor)) {  // checked_in_file_order: integers in [-128, 127]
      for (const float value : tensor->values)
        out->push_back(static_cast<uint8_t>(static_cast<int8_t>(value)));
      continue;
    }
    for (const float value : tensor->values) {
      uint32_t bits;
      std::memcpy(&bits, &value, sizeof(bits));
      append_le32(bits, out);
    }
  }
}

}  // namespace

const Tensor* SafetensorsFile::find(const std::string& name) const {
  for (const Tensor& tensor : tensors)
    if (tensor.name == name) return &tensor;
  return nullptr;
}

size_t safetensors_dtype_size(const std::string& dtype) {
  const DtypeInfo* info = find_dtype(dtype);
  return info ? info->bytes : 0;
}

SafetensorsFile parse_safetensors(const uint8_t* data, size_t size,
                                  const std::string& source_name) {
  if (data == nullptr && size != 0) throw ModelFileError(source_name, "", "no data (null pointer)");
  static const uint8_t kEmpty = 0;
  return SafetensorsParser(data ? data : &kEmpty, size, source_name).parse();
}

SafetensorsFile read_safetensors(const std::string& path) {
  const std::vector<uint8_t> bytes = read_file_bytes(path, kMaxModelFileBytes);
  return parse_safetensors(bytes.data(), bytes.size(), path);
}

std::vector<uint8_t> serialize_tensor_data(const std::vector<Tensor>& tensors) {
  std::vector<uint8_t> data;
  append_tensor_data(checked_in_file_order(tensors), &data);
  return data;
}

std::vector<uint8_t> serialize_safetensors(const SafetensorsFile& file) {
  const std::vector<const Tensor*> ordered = checked_in_file_order(file.tensors);
  std::string header = "{";
  if (!file.metadata.empty()) {
    header += std::string("\"") + kMetadataKey + "\":{";
    bool first = true;
    for (const auto& [key, value] : file.metadata) {
      const std::string field = std::string(kMetadataKey) + " key " + quote_for_message(key);
      header += (first ? "" : ",") + json_string(key, field) + ":" + json_string(value, field);
      first = false;
    }
    header += "}";
  }
  uint64_t offset = 0;
  for (const Tensor* tensor : ordered) {
    const uint64_t end = offset + written_bytes(*tensor) * tensor->values.size();
    if (header.size() > 1) header += ",";
    header += json_string(tensor->name, tensor_field(tensor->name)) + ":{\"dtype\":\"" +
              (is_int8(*tensor) ? "I8" : "F32") + "\",\"shape\":[";
    for (size_t i = 0; i < tensor->shape.size(); ++i)
      header += (i ? "," : "") + std::to_string(tensor->shape[i]);
    header += "],\"data_offsets\":[" + std::to_string(offset) + "," + std::to_string(end) + "]}";
    offset = end;
  }
  header += "}";
  header.append((8 - header.size() % 8) % 8, ' ');  // data region starts 8-byte aligned

  std::vector<uint8_t> out;
  out.reserve(kHeaderLengthBytes + header.size() + offset);
  const uint64_t header_length = header.size();
  for (uint64_t i = 0; i < kHeaderLengthBytes; ++i)
    out.push_back(static_cast<uint8_t>(header_length >> (8 * i)));
  out.insert(out.end(), header.begin(), header.end());
  append_tensor_data(ordered, &out);
  return out;
}

void write_safetensors_atomic(const std::string& path, const SafetensorsFile& file) {
  write_file_atomic(path, serialize_safetensors(file));
}

}  // namespace evade
