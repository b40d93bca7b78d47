// Writing output files whole or not at all: content goes to "<path>.tmp", then rename().
#pragma once

#include <string>

namespace evade::cli {

// Throws CliError naming the path if the file cannot be written.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace evade::cli
