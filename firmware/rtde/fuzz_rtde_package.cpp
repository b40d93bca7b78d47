// libFuzzer target: no byte stream may crash, hang or read out of bounds in the RTDE package
// stream and parsers, and every package a parser accepts must be written back byte for byte.
// Input: byte 0 picks the data-package recipe's types (two bits per field, four fields), the
// rest is a TCP byte stream cut into chunks of (byte 1 % 64 + 1) bytes, as a socket may deliver it.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "evade/rtde/package_stream.hpp"
#include "evade/rtde/rtde_package.hpp"

namespace {

using namespace evade::rtde;

void same_or_abort(const Package& p, const uint8_t* bytes, size_t n) {
  if (n != kHeaderBytes + p.payload_size) std::abort();
  if (bytes[2] != p.type) std::abort();
  if (std::memcmp(bytes + kHeaderBytes, p.payload, p.payload_size) != 0) std::abort();
}

Recipe recipe_of(uint8_t selector) {
  constexpr FieldType kChoice[4] = {FieldType::kVector6d, FieldType::kInt32, FieldType::kUint32,
                                    FieldType::kBool};
  Recipe r;
  r.id = 1;
  r.variables.count = 4;
  for (int i = 0; i < 4; ++i) {
    std::snprintf(r.variables.names[i], sizeof r.variables.names[i], "v%d", i);
    r.types[i] = kChoice[(selector >> (2 * i)) & 3];
    r.payload_bytes += field_bytes(r.types[i]);
  }
  return r;
}

void exercise(const Package& p, const Recipe& data_recipe) {
  uint8_t out[kMaxPackageBytes];
  uint16_t version;
  bool accepted;
  ControllerVersion cv;
  TextMessage text;
  double frequency;
  VariableList names;
  RecipeValues values;
  if (parse_protocol_version_request(p, &version, nullptr))
    same_or_abort(p, out, write_protocol_version_request(out, sizeof out, version));
  if (parse_accepted(p, &accepted, nullptr))
    same_or_abort(p, out,
                  write_accepted(out, sizeof out, static_cast<PackageType>(p.type), accepted));
  if (parse_controller_version(p, &cv, nullptr))
    same_or_abort(p, out, write_controller_version(out, sizeof out, cv));
  if (parse_text_message(p, &text, nullptr)) {
    // Embedded NUL bytes shorten the C strings: only NUL-free texts round-trip.
    if (std::memchr(p.payload, 0, p.payload_size - 1) == nullptr)
      same_or_abort(p, out,
                    write_text_message(out, sizeof out, text.message, text.source,
                                       static_cast<TextLevel>(text.level)));
  }
  if (parse_setup_outputs_request(p, &frequency, &names, nullptr))
    same_or_abort(p, out, write_setup_outputs_request(out, sizeof out, frequency, names));
  if (parse_setup_inputs_request(p, &names, nullptr))
    same_or_abort(p, out, write_setup_inputs_request(out, sizeof out, names));
  Recipe reply = data_recipe;
  if (parse_setup_reply(p, &reply, nullptr))
    same_or_abort(p, out,
                  write_setup_reply(out, sizeof out, static_cast<PackageType>(p.type), reply));
  if (parse_data_package(p, data_recipe, &values, nullptr))
    same_or_abort(p, out, write_data_package(out, sizeof out, data_recipe, values));
  RtdeError err;
  uint8_t id;
  if (!peek_recipe_id(p, &id, &err) && err.message[0] == '\0') std::abort();  // errors say why
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const Recipe recipe = recipe_of(data[0]);
  const size_t chunk = data[1] % 64 + 1;
  static PackageStream stream;  // 8 KB: static, not on the fuzzer's stack
  stream.clear();
  for (size_t at = 2; at < size;) {
    size_t n = size - at < chunk ? size - at : chunk;
    if (n > stream.write_capacity()) n = stream.write_capacity();
    std::memcpy(stream.write_space(), data + at, n);
    stream.commit(n);
    at += n;
    while (true) {
      Package p;
      RtdeError err;
      const PackageStream::Next next = stream.next(&p, &err);
      if (next == PackageStream::Next::kNeedMore) break;
      if (next == PackageStream::Next::kError) {
        if (err.message[0] == '\0') std::abort();
        return 0;  // a broken stream: the connection would be closed
      }
      exercise(p, recipe);
    }
  }
  return 0;
}
