#include "evade/codegen/output_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace evade {
namespace {

std::string errno_text() {
  return std::strerror(errno);
}

// Writes contents to a fresh temporary next to path; returns its name.
std::string write_temporary(const std::string& path, const std::string& contents) {
  std::string temp = path + ".tmp.XXXXXX";
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) throw OutputFileError(path + ": cannot create a temporary file: " + errno_text());
  const auto fail = [&](const std::string& what) {
    const std::string reason = errno_text();
    ::close(fd);
    ::unlink(temp.c_str());
    throw OutputFileError(path + ": " + what + ": " + reason);
  };
  if (::fchmod(fd, 0644) != 0) fail("cannot set permissions");
  size_t done = 0;
  while (done < contents.size()) {
    const ssize_t put = ::write(fd, contents.data() + done, contents.size() - done);
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) fail("write failed");
    done += static_cast<size_t>(put);
  }
  if (::fsync(fd) != 0) fail("fsync failed");
  if (::close(fd) != 0) {
    const std::string reason = errno_text();
    ::unlink(temp.c_str());
    throw OutputFileError(path + ": close failed: " + reason);
  }
  return temp;
}

}  // namespace

void write_files_all_or_nothing(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::string> temps;
  try {
    for (const auto& [path, contents] : files) temps.push_back(write_temporary(path, contents));
  } catch (...) {
    for (const std::string& temp : temps) ::unlink(temp.c_str());
    throw;
  }
  for (size_t k = 0; k < files.size(); ++k) {
    if (::rename(temps[k].c_str(), files[k].first.c_str()) == 0) continue;
    const std::string reason = errno_text();
    // A half-replaced set would mix two models: remove what is already in place.
    for (size_t done = 0; done < k; ++done) ::unlink(files[done].first.c_str());
    for (size_t rest = k; rest < files.size(); ++rest) ::unlink(temps[rest].c_str());
    throw OutputFileError(files[k].first + ": cannot rename " + temps[k] +
                          " into place: " + reason);
  }
}

}  // namespace evade
