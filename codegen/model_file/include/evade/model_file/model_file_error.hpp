// ModelFileError: the one exception for a refused model file. Its message reads
//   "<source>: <field>: <problem> (at byte offset N)"
// where source is the file (or what the bytes came from), field is the header key, tensor or
// metadata key at fault, and the byte offset is given whenever it is known exactly, so a user can
// find the bad bytes with a hex dump.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace evade {

class ModelFileError : public std::runtime_error {
 public:
  static constexpr uint64_t kNoOffset = std::numeric_limits<uint64_t>::max();

  ModelFileError(const std::string& source, const std::string& field, const std::string& problem,
                 uint64_t byte_offset = kNoOffset);

  const std::string& source() const { return source_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }
  bool has_byte_offset() const { return byte_offset_ != kNoOffset; }
  uint64_t byte_offset() const { return byte_offset_; }

 private:
  std::string source_;
  std::string field_;
  std::string problem_;
  uint64_t byte_offset_;
};

// Text taken from a file, made safe to print: quoted, control and non-ASCII bytes escaped as \xNN,
// cut to max_chars (hostile names must not garble a terminal or flood a log).
std::string quote_for_message(const std::string& text, size_t max_chars = 80);

}  // namespace evade
