// The safetensors container: bit-exact round trips, byte-for-byte agreement with the official
// writer, and refusal (with the field and offset named) of every malformed file.
#include <dirent.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "evade/model_file/safetensors.hpp"

namespace {

using evade::ModelFileError;
using evade::SafetensorsFile;
using evade::Tensor;

using Bytes = std::vector<uint8_t>;

// Little-endian bytes of float32 values.
Bytes f32_bytes(std::initializer_list<float> values) {
  Bytes out;
  for (const float value : values) {
    uint32_t bits;
    std::memcpy(&bits, &value, 4);
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(bits >> (8 * i)));
  }
  return out;
}

// A file image: 8-byte length, header (padded with spaces to a multiple of 8 if pad), data.
Bytes make_file(std::string header, const Bytes& data, bool pad = true) {
  if (pad) header.append((8 - header.size() % 8) % 8, ' ');
  Bytes out;
  const uint64_t length = header.size();
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<uint8_t>(length >> (8 * i)));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

SafetensorsFile parse(const Bytes& bytes) {
  return evade::parse_safetensors(bytes.data(), bytes.size(), "test.safetensors");
}

// Parses bytes expecting a refusal whose message contains every fragment; returns the error.
ModelFileError expect_refused(const Bytes& bytes, std::initializer_list<std::string> fragments) {
  try {
    parse(bytes);
  } catch (const ModelFileError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("test.safetensors"), std::string::npos) << message;
    for (const std::string& fragment : fragments)
      EXPECT_NE(message.find(fragment), std::string::npos)
          << "message lacks \"" << fragment << "\": " << message;
    return error;
  }
  ADD_FAILURE() << "file was accepted";
  return ModelFileError("", "", "");
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), 4 * a.size()) == 0);
}

Tensor make_tensor(const std::string& name, std::vector<int64_t> shape, std::vector<float> values) {
  Tensor tensor;
  tensor.name = name;
  tensor.shape = std::move(shape);
  tensor.values = std::move(values);
  return tensor;
}

// Tensors with awkward values (signed zero, subnormal, extremes) and awkward shapes.
SafetensorsFile sample_file() {
  SafetensorsFile file;
  file.metadata["format"] = "pt";
  file.metadata["note"] = "quote \" backslash \\ newline \n unicode \xc3\xbc";
  const float inf = std::numeric_limits<float>::infinity();
  file.tensors.push_back(make_tensor(
      "weight", {2, 3},
      {-0.0f, std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max(),
       std::numeric_limits<float>::lowest(), 1.0f / 3.0f, inf}));
  file.tensors.push_back(make_tensor("bias", {3}, {1.0f, -2.5f, 1e-30f}));
  file.tensors.push_back(make_tensor("scalar", {}, {42.0f}));
  file.tensors.push_back(make_tensor("empty", {0, 5}, {}));
  return file;
}

// A fresh directory for files, removed with its contents at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string pattern = ::testing::TempDir() + "evade_model_file_XXXXXX";
    path_ = ::mkdtemp(pattern.data());
  }
  ~TempDir() {
    for (const std::string& name : entries()) ::unlink((path_ + "/" + name).c_str());
    ::rmdir(path_.c_str());
  }
  const std::string& path() const { return path_; }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    if (DIR* dir = ::opendir(path_.c_str())) {
      while (const dirent* entry = ::readdir(dir))
        if (std::strcmp(entry->d_name, ".") != 0 && std::strcmp(entry->d_name, "..") != 0)
          names.push_back(entry->d_name);
      ::closedir(dir);
    }
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::string path_;
};

Bytes read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// One F32 tensor "a" of shape [2] at [0, 8): the smallest interesting valid file.
const char* kTinyHeader = R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})";

TEST(Safetensors, RoundTripThroughFileKeepsEveryBit) {
  TempDir dir;
  const std::string path = dir.path() + "/model.safetensors";
  const SafetensorsFile original = sample_file();
  evade::write_safetensors_atomic(path, original);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"model.safetensors"}) << "temporary file left";

  const SafetensorsFile loaded = evade::read_safetensors(path);
  EXPECT_EQ(loaded.metadata, original.metadata);
  ASSERT_EQ(loaded.tensors.size(), original.tensors.size());
  for (const Tensor& expected : original.tensors) {
    const Tensor* actual = loaded.find(expected.name);
    ASSERT_NE(actual, nullptr) << expected.name;
    EXPECT_EQ(actual->shape, expected.shape) << expected.name;
    EXPECT_TRUE(same_bits(actual->values, expected.values)) << expected.name;
    EXPECT_EQ(actual->stored_dtype, "F32");
    for (const float value : actual->values) EXPECT_FALSE(std::isnan(value)) << expected.name;
  }
  // Parsed tensors come sorted by name; writing them again reproduces the file exactly.
  for (size_t i = 1; i < loaded.tensors.size(); ++i)
    EXPECT_LT(loaded.tensors[i - 1].name, loaded.tensors[i].name);
  EXPECT_EQ(evade::serialize_safetensors(loaded), read_bytes(path));
}

TEST(Safetensors, SerializationIsDeterministicSortedAndAligned) {
  SafetensorsFile file = sample_file();
  const Bytes first = evade::serialize_safetensors(file);
  std::reverse(file.tensors.begin(), file.tensors.end());
  EXPECT_EQ(evade::serialize_safetensors(file), first) << "tensor order must not matter";

  uint64_t header_length = 0;
  for (int i = 0; i < 8; ++i) header_length |= uint64_t{first[i]} << (8 * i);
  EXPECT_EQ((8 + header_length) % 8, 0u) << "data region must start 8-byte aligned";
  const std::string header(first.begin() + 8, first.begin() + 8 + header_length);
  // "__metadata__" first, then tensors by name; the data region in the same order.
  EXPECT_EQ(header.find("{\"__metadata__\":{\"format\":\"pt\","), 0u) << header;
  EXPECT_LT(header.find("\"bias\""), header.find("\"empty\""));
  EXPECT_LT(header.find("\"empty\""), header.find("\"scalar\""));
  EXPECT_LT(header.find("\"scalar\""), header.find("\"weight\""));
  EXPECT_NE(header.find(R"("bias":{"dtype":"F32","shape":[3],"data_offsets":[0,12]})"),
            std::string::npos)
      << header;
  EXPECT_NE(header.find(R"("scalar":{"dtype":"F32","shape":[],"data_offsets":[12,16]})"),
            std::string::npos)
      << header;
}

// The official writer (safetensors.torch.save_file, Rust serialize) emits compact JSON, keys
// dtype/shape/data_offsets in that order, and pads the header with spaces to a multiple of 8.
TEST(Safetensors, WritesTheSameBytesAsTheOfficialWriter) {
  const std::string header = R"({"attn.0":{"dtype":"F32","shape":[1,2,3],"data_offsets":[0,24]}})";
  ASSERT_EQ(header.size(), 64u);  // already aligned: no padding
  const Bytes expected = make_file(header, f32_bytes({0, 1, 2, 3, 4, 5}));
  SafetensorsFile file;
  file.tensors.push_back(make_tensor("attn.0", {1, 2, 3}, {0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(evade::serialize_safetensors(file), expected);

  const std::string padded = R"({"attn0":{"dtype":"F32","shape":[1,1,2,3],"data_offsets":[0,24]}})";
  const Bytes expected_padded = make_file(padded, f32_bytes({0, 1, 2, 3, 4, 5}));
  ASSERT_EQ(expected_padded.size(), 8u + 72u + 24u);  // 65 header bytes + 7 spaces
  file.tensors[0] = make_tensor("attn0", {1, 1, 2, 3}, {0, 1, 2, 3, 4, 5});
  EXPECT_EQ(evade::serialize_safetensors(file), expected_padded);

  SafetensorsFile metadata_only;
  metadata_only.metadata["framework"] = "pt";
  EXPECT_EQ(evade::serialize_safetensors(metadata_only),
            make_file(R"({"__metadata__":{"framework":"pt"}})", {}));
  EXPECT_EQ(evade::serialize_safetensors(SafetensorsFile{}), make_file("{}", {}));
}

// A file built byte by byte as Python's safetensors would write an SB3 actor state_dict (sorted
// keys, space padding), plus the liberties other writers take: extra padding, data not in name
// order, whitespace in the JSON.
TEST(Safetensors, ReadsAHandWrittenPythonStyleFile) {
  const std::string header =
      R"({"__metadata__":{"format":"pt"},)"
      R"("latent_pi.0.bias":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
      R"("latent_pi.0.weight":{"dtype":"F32","shape":[2,3],"data_offsets":[8,32]}})";
  Bytes data = f32_bytes({0.5f, -0.25f});
  const Bytes weight = f32_bytes({1, 2, 3, -4, -5, -6});
  data.insert(data.end(), weight.begin(), weight.end());
  const Bytes bytes = make_file(header, data);
  EXPECT_EQ(bytes[8 + header.size()], ' ') << "header should need padding for this test";

  const SafetensorsFile file = parse(bytes);
  EXPECT_EQ(file.metadata.at("format"), "pt");
  ASSERT_EQ(file.tensors.size(), 2u);
  const Tensor* w = file.find("latent_pi.0.weight");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(w->values, (std::vector<float>{1, 2, 3, -4, -5, -6}));
  EXPECT_EQ(w->file_offset, 8 + (header.size() + 7) / 8 * 8 + 8);
  EXPECT_EQ(file.find("latent_pi.0.bias")->values, (std::vector<float>{0.5f, -0.25f}));
  EXPECT_EQ(evade::serialize_safetensors(file), bytes) << "ours writes the same bytes";

  // Data region in reverse name order, generous padding and whitespace: still valid.
  const std::string loose =
      "{ \"b\" : {\"shape\": [1], \"dtype\": \"F32\", \"data_offsets\": [4, 8]},\n"
      "  \"a\" : {\"dtype\": \"F32\", \"shape\": [1], \"data_offsets\": [0, 4]} }"
      "                 ";
  const SafetensorsFile reordered = parse(make_file(loose, f32_bytes({7, 9}), false));
  EXPECT_EQ(reordered.find("a")->values, std::vector<float>{7});
  EXPECT_EQ(reordered.find("b")->values, std::vector<float>{9});
}

TEST(Safetensors, ConvertsF64F16AndBF16ToFloat32) {
  Bytes data;
  const double doubles[] = {1.5, -0.1, 1e300};
  for (const double value : doubles) {
    uint64_t bits;
    std::memcpy(&bits, &value, 8);
    for (int i = 0; i < 8; ++i) data.push_back(static_cast<uint8_t>(bits >> (8 * i)));
  }
  // F16: 1.0, -2.0, 65504 (max), 2^-24 (smallest subnormal), +inf.
  // BF16: 1.0, -3.0.
  for (const uint16_t half : {0x3c00, 0xc000, 0x7bff, 0x0001, 0x7c00, 0x3f80, 0xc040}) {
    data.push_back(static_cast<uint8_t>(half & 0xff));
    data.push_back(static_cast<uint8_t>(half >> 8));
  }
  const std::string header = R"({"d":{"dtype":"F64","shape":[3],"data_offsets":[0,24]},)"
                             R"("h":{"dtype":"F16","shape":[5],"data_offsets":[24,34]},)"
                             R"("z":{"dtype":"BF16","shape":[2],"data_offsets":[34,38]}})";
  const SafetensorsFile file = parse(make_file(header, data));
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(file.find("d")->stored_dtype, "F64");
  EXPECT_TRUE(same_bits(file.find("d")->values, {1.5f, static_cast<float>(-0.1), inf}));
  EXPECT_TRUE(
      same_bits(file.find("h")->values, {1.0f, -2.0f, 65504.0f, std::ldexp(1.0f, -24), inf}));
  EXPECT_TRUE(same_bits(file.find("z")->values, {1.0f, -3.0f}));
}

TEST(Safetensors, RefusesDtypesThatCannotHoldWeights) {
  expect_refused(
      make_file(R"({"steps":{"dtype":"I64","shape":[1],"data_offsets":[0,8]}})", Bytes(8, 0)),
      {"tensor 'steps'", "dtype 'I64'", "F32"});
  expect_refused(
      make_file(R"({"a":{"dtype":"F33","shape":[1],"data_offsets":[0,4]}})", Bytes(4, 0)),
      {"tensor 'a'", "unknown dtype 'F33'"});
  expect_refused(make_file(R"({"a":{"dtype":32,"shape":[1],"data_offsets":[0,4]}})", Bytes(4, 0)),
                 {"tensor 'a'", "dtype"});
}

TEST(Safetensors, RefusesEveryTruncationOfAValidFile) {
  const Bytes valid = evade::serialize_safetensors(sample_file());
  ASSERT_NO_THROW(parse(valid));
  for (size_t length = 0; length < valid.size(); ++length) {
    const Bytes truncated(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(length));
    EXPECT_THROW(parse(truncated), ModelFileError) << "length " << length;
  }
  // Also from a null pointer.
  EXPECT_THROW(evade::parse_safetensors(nullptr, 0, "null"), ModelFileError);
}

TEST(Safetensors, RefusesAHeaderLengthPastTheEnd) {
  Bytes bytes = make_file(kTinyHeader, f32_bytes({1, 2}));
  bytes[0] = static_cast<uint8_t>(bytes.size());  // longer than what follows the length field
  const ModelFileError error = expect_refused(bytes, {"header length", "byte offset 0"});
  EXPECT_EQ(error.field(), "header length");
  EXPECT_EQ(error.byte_offset(), 0u);

  Bytes huge = bytes;
  for (int i = 0; i < 8; ++i) huge[i] = 0xff;
  expect_refused(huge, {"header length", "exceeds the limit"});
  expect_refused(Bytes{1, 0, 0}, {"header length"});
}

TEST(Safetensors, RefusesInvalidJson) {
  const ModelFileError error =
      expect_refused(make_file(R"({"a":{"dtype":"F32",)", {}), {"header", "invalid JSON"});
  EXPECT_TRUE(error.has_byte_offset());
  EXPECT_GE(error.byte_offset(), 8u);
  expect_refused(make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}} trailing)",
                           Bytes(4, 0), false),
                 {"header", "invalid JSON"});
  expect_refused(make_file("{\"a\xff\":{}}", {}), {"header", "invalid JSON"});  // not UTF-8
  expect_refused(make_file(std::string("{\"a\":1}\0\0\0\0\0\0\0\0", 16), {}, false),
                 {"header", "NUL byte", "byte offset 15"});  // NUL padding
  expect_refused(make_file(R"({"a":1e999})", {}), {"header", "invalid JSON"});
}

TEST(Safetensors, RefusesAHeaderThatIsNotAnObject) {
  expect_refused(make_file("[1, 2]", {}), {"header", "JSON object", "byte offset 8"});
  expect_refused(make_file(R"("text")", {}), {"header", "JSON object"});
  expect_refused(make_file(R"({"a":[1,2]})", {}), {"tensor 'a'", "entry must be an object"});
}

TEST(Safetensors, RefusesMetadataThatIsNotStrings) {
  expect_refused(make_file(R"({"__metadata__":{"obs_dim":20}})", {}),
                 {"__metadata__ key 'obs_dim'", "must be a string"});
  expect_refused(make_file(R"({"__metadata__":["a"]})", {}), {"__metadata__", "object"});
}

TEST(Safetensors, RefusesShapesThatDisagreeWithOffsets) {
  const ModelFileError error = expect_refused(
      make_file(R"({"a":{"dtype":"F32","shape":[2,3],"data_offsets":[0,20]}})", Bytes(20, 0)),
      {"tensor 'a'", "data_offsets", "[0, 20)", "needs 24", "byte offset"});
  EXPECT_EQ(error.field(), "tensor 'a'");
  expect_refused(
      make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[4,0]}})", Bytes(8, 0)),
      {"tensor 'a'", "begin > end"});
  expect_refused(make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0]}})", Bytes(8, 0)),
                 {"tensor 'a'", "data_offsets"});
  expect_refused(
      make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,-8]}})", Bytes(8, 0)),
      {"tensor 'a'", "data_offsets"});
}

TEST(Safetensors, RefusesOffsetsPastTheEnd) {
  expect_refused(
      make_file(R"({"a":{"dtype":"F32","shape":[250],"data_offsets":[0,1000]}})", Bytes(24, 0)),
      {"tensor 'a'", "data_offsets", "24-byte data region"});
  expect_refused(
      make_file(
          R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[18446744073709551612,18446744073709551615]}})",
          Bytes(4, 0)),
      {"tensor 'a'", "data_offsets"});
}

TEST(Safetensors, RefusesOverlapsGapsAndTrailingBytes) {
  expect_refused(make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                           R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                           Bytes(12, 0)),
                 {"tensor 'b'", "overlaps tensor 'a'"});
  expect_refused(make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                           R"("b":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})",
                           Bytes(8, 0)),
                 {"overlaps"});
  expect_refused(
      make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", Bytes(8, 0)),
      {"tensor 'a'", "belong to no tensor"});
  expect_refused(make_file(kTinyHeader, Bytes(12, 0)), {"data region", "after the last tensor"});
}

TEST(Safetensors, RefusesBadShapes) {
  const auto with_shape = [](const std::string& shape) {
    return make_file(R"({"a":{"dtype":"F32","shape":)" + shape + R"(,"data_offsets":[0,4]}})",
                     Bytes(4, 0));
  };
  expect_refused(with_shape("[-1]"), {"tensor 'a'", "shape", "non-negative"});
  expect_refused(with_shape("[1.0]"), {"tensor 'a'", "shape"});
  expect_refused(with_shape("[\"1\"]"), {"tensor 'a'", "shape"});
  expect_refused(with_shape("1"), {"tensor 'a'", "shape"});
  expect_refused(with_shape("[1,1,1,1,1,1,1,1,1]"), {"tensor 'a'", "rank 9"});
  expect_refused(with_shape("[4294967296,4294967296,4294967296]"), {"tensor 'a'", "overflows"});
  expect_refused(with_shape("[4611686018427387904]"), {"tensor 'a'", "overflows"});
}

TEST(Safetensors, RefusesAmbiguousOrIncompleteEntries) {
  expect_refused(make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                           R"("a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})",
                           Bytes(4, 0)),
                 {"'a'", "twice"});
  expect_refused(
      make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4],"x":1}})", Bytes(4, 0)),
      {"tensor 'a'", "unknown key 'x'"});
  expect_refused(make_file(R"({"a":{"dtype":"F32","data_offsets":[0,4]}})", Bytes(4, 0)),
                 {"tensor 'a'", "missing \"shape\""});
  expect_refused(make_file(R"({"":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", Bytes(4, 0)),
                 {"tensor ''", "empty"});
  expect_refused(make_file("{\"a\":" + std::string(50, '[') + std::string(50, ']') + "}", {}),
                 {"header", "nested deeper"});
  std::string many = "{\"a\":[0";
  for (int i = 0; i < 1'000'000; ++i) many += ",0";
  expect_refused(make_file(many + "]}", {}), {"header", "more than 1000000 values"});
}

TEST(Safetensors, MessagesDoNotEchoRawBytes) {
  const ModelFileError error = expect_refused(
      make_file("{\"a\\u001b[31m\":{\"dtype\":\"F32\",\"shape\":[1],\"data_offsets\":[0,8]}}",
                Bytes(8, 0)),
      {"data_offsets"});
  EXPECT_EQ(std::string(error.what()).find('\x1b'), std::string::npos) << error.what();
  EXPECT_NE(std::string(error.what()).find("\\x1b"), std::string::npos) << error.what();
}

TEST(Safetensors, SerializeRefusesInconsistentTensors) {
  SafetensorsFile file;
  file.tensors.push_back(make_tensor("a", {2, 2}, {1, 2, 3}));
  EXPECT_THROW(evade::serialize_safetensors(file), ModelFileError);
  file.tensors[0] = make_tensor("a", {-1}, {});
  EXPECT_THROW(evade::serialize_safetensors(file), ModelFileError);
  file.tensors[0] = make_tensor("a", {1}, {1});
  file.tensors.push_back(make_tensor("a", {1}, {2}));
  EXPECT_THROW(evade::serialize_safetensors(file), ModelFileError);
  file.tensors.pop_back();
  file.tensors.push_back(make_tensor("__metadata__", {1}, {2}));
  EXPECT_THROW(evade::serialize_safetensors(file), ModelFileError);
  file.tensors.pop_back();
  file.metadata["bad"] = "\xff";
  EXPECT_THROW(evade::serialize_safetensors(file), ModelFileError);
}

TEST(Safetensors, FailedWriteLeavesTheOldFileAndNoTemporary) {
  TempDir dir;
  const std::string path = dir.path() + "/model.safetensors";
  evade::write_safetensors_atomic(path, sample_file());
  const Bytes before = read_bytes(path);

  SafetensorsFile broken = sample_file();
  broken.tensors[0].values.pop_back();
  EXPECT_THROW(evade::write_safetensors_atomic(path, broken), ModelFileError);
  EXPECT_EQ(read_bytes(path), before);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"model.safetensors"});

  // Overwriting with a new file replaces it whole.
  SafetensorsFile other;
  other.tensors.push_back(make_tensor("x", {1}, {3}));
  evade::write_safetensors_atomic(path, other);
  EXPECT_EQ(read_bytes(path), evade::serialize_safetensors(other));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"model.safetensors"});

  EXPECT_THROW(evade::write_safetensors_atomic(dir.path() + "/missing/dir/m.safetensors", other),
               ModelFileError);
}

TEST(Safetensors, ReadRefusesWhatIsNotAFile) {
  TempDir dir;
  EXPECT_THROW(evade::read_safetensors(dir.path() + "/absent.safetensors"), ModelFileError);
  try {
    evade::read_safetensors(dir.path());
    ADD_FAILURE() << "a directory was read";
  } catch (const ModelFileError& error) {
    EXPECT_NE(std::string(error.what()).find("not a regular file"), std::string::npos);
  }
  // A FIFO is refused at once rather than waited on.
  const std::string fifo = dir.path() + "/fifo.safetensors";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW(evade::read_safetensors(fifo), ModelFileError);
}

}  // namespace
