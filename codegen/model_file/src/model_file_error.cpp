#include "evade/model_file/model_file_error.hpp"

#include <cstdio>

namespace evade {
namespace {

std::string format_message(const std::string& source, const std::string& field,
                           const std::string& problem, uint64_t byte_offset) {
  std::string message = source + ": ";
  if (!field.empty()) message += field + ": ";
  message += problem;
  if (byte_offset != ModelFileError::kNoOffset)
    message += " (at byte offset " + std::to_string(byte_offset) + ")";
  return message;
}

}  // namespace

ModelFileError::ModelFileError(const std::string& source, const std::string& field,
                               const std::string& problem, uint64_t byte_offset)
    : std::runtime_error(format_message(source, field, problem, byte_offset)),
      source_(source),
      field_(field),
      problem_(problem),
      byte_offset_(byte_offset) {}

std::string quote_for_message(const std::string& text, size_t max_chars) {
  std::string out = "'";
  size_t shown = 0;
  for (const char c : text) {
    if (shown == max_chars) {
      out += "...";
      break;
    }
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f && c != '\\' && c != '\'') {
      out += c;
    } else {
      char escaped[5];
      std::snprintf(escaped, sizeof(escaped), "\\x%02x", byte);
      out += escaped;
    }
    ++shown;
  }
  return out + "'";
}

}  // namespace evade
