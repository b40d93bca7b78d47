// Writes a set of files all or nothing: each is written to a temporary in its directory, fsynced,
// and only when every one succeeded are they renamed into place.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace evade {

struct OutputFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// files: (path, contents). On any failure the temporaries (and files this call already renamed
// into place) are removed and OutputFileError says which path failed and why.
void write_files_all_or_nothing(const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace evade
