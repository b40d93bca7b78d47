// JSON parsing for untrusted text: nlohmann-json, plus a nesting limit and a refusal of duplicate
// object keys (nlohmann keeps the last duplicate silently; a header with two entries for one
// tensor is ambiguous, so it is refused).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace evade {

// Parses [begin, end). On failure throws ModelFileError(source, field, ...) with the byte offset
// base_offset + position of the error, where nlohmann reports one.
nlohmann::json parse_bounded_json(const char* begin, const char* end, int max_depth,
                                  const std::string& source, const std::string& field,
                                  uint64_t base_offset);

}  // namespace evade
