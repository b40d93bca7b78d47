#include "file_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "evade/model_file/model_file_error.hpp"

namespace evade {
namespace {

std::string errno_text() {
  return std::strerror(errno);
}

// Closes a descriptor on every exit path.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() { reset(); }
  int get() const { return fd_; }
  // Closes now; false (errno set) if close reported an error, which can mean lost writes.
  bool reset() {
    if (fd_ < 0) return true;
    const int result = ::close(fd_);
    fd_ = -1;
    return result == 0;
  }

 private:
  int fd_;
};

std::string directory_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

}  // namespace

std::vector<uint8_t> read_file_bytes(const std::string& path, uint64_t max_bytes) {
  // O_NONBLOCK: opening a FIFO must not hang; it is refused as not a regular file below.
  FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0) throw ModelFileError(path, "", "cannot open for reading: " + errno_text());
  struct stat info;
  if (::fstat(fd.get(), &info) != 0) throw ModelFileError(path, "", "cannot stat: " + errno_text());
  if (!S_ISREG(info.st_mode)) throw ModelFileError(path, "", "is not a regular file");
  const auto size = static_cast<uint64_t>(info.st_size);
  if (size > max_bytes)
    throw ModelFileError(path, "",
                         "file is " + std::to_string(size) + " bytes, more than the " +
                             std::to_string(max_bytes) + "-byte limit for a model file");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t got = ::read(fd.get(), bytes.data() + done, bytes.size() - done);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw ModelFileError(path, "", "read failed: " + errno_text(), done);
    if (got == 0) throw ModelFileError(path, "", "file shrank while being read", done);
    done += static_cast<size_t>(got);
  }
  return bytes;
}

void write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  const std::string directory = directory_of(path);
  std::string temp_path = path + ".tmp.XXXXXX";  // same directory, so rename() is atomic
  FileDescriptor fd(::mkstemp(temp_path.data()));
  if (fd.get() < 0)
    throw ModelFileError(path, "",
                         "cannot create a temporary file in " + directory + ": " + errno_text());
  // From here on, any failure removes the temporary file.
  const auto fail = [&](const std::string& what) {
    const std::string reason = errno_text();
    fd.reset();
    ::unlink(temp_path.c_str());
    throw ModelFileError(path, "", what + ": " + reason);
  };
  if (::fchmod(fd.get(), 0644) != 0) fail("cannot set permissions of " + temp_path);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t put = ::write(fd.get(), bytes.data() + done, bytes.size() - done);
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) fail("write to " + temp_path + " failed");
    done += static_cast<size_t>(put);
  }
  if (::fsync(fd.get()) != 0) fail("fsync of " + temp_path + " failed");
  if (!fd.reset()) fail("close of " + temp_path + " failed");
  if (::rename(temp_path.c_str(), path.c_str()) != 0) fail("cannot rename " + temp_path);
  // Make the rename itself durable. The new file is complete either way, so a directory that
  // cannot be opened or synced (some file systems refuse) is not an error.
  FileDescriptor dir(::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir.get() >= 0) ::fsync(dir.get());
}

}  // namespace evade
