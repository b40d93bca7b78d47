// JSON parsing for untrusted text: nlohmann-json, plus limits on nesting and on the number of
// values (which bounds the memory of the parsed tree), and a refusal of duplicate object keys
// (nlohmann keeps the last duplicate silently; a header with two entries for one tensor is
// ambiguous, so it is refused).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace evade {

// Parses [begin, end). On failure throws ModelFileError(source, field, ...) with the byte offset
// base_offset + position of the error, where nlohmann reports one.
nlohmann::json parse_bounded_json(const char* begin, const char* end, int max_depth,
                                  uint64_t max_values, const std::string& source,
                                  const std::string& field, uint64_t base_offset);

}  // namespace evade
