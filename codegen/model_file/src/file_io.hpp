// Whole-file reading with a size limit, and crash-safe replacement of a file (POSIX).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace evade {

// The bytes of path; throws ModelFileError if it cannot be read or is larger than max_bytes.
std::vector<uint8_t> read_file_bytes(const std::string& path, uint64_t max_bytes);

// Writes bytes to a temporary file in path's directory, fsyncs it, renames it over path and
// fsyncs the directory. On any failure the temporary file is removed and path is untouched.
void write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace evade
