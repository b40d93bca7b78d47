// PackageStream: cuts a TCP byte stream into complete RTDE packages, in a fixed buffer.
//
// The caller reads from its socket into write_space(), commit()s what arrived, then calls next()
// until it says kNeedMore. A header whose declared size is below 3 or above kMaxPackageBytes is
// an error the stream cannot recover from (there is no way to find the next package); the
// connection has to be closed. No allocation: the buffer holds two maximal packages.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "evade/rtde/big_endian.hpp"
#include "evade/rtde/rtde_package.hpp"

namespace evade {
namespace rtde {

class PackageStream {
 public:
  enum class Next { kPackage, kNeedMore, kError };

  uint8_t* write_space() {
    compact();
    return buf_ + end_;
  }
  size_t write_capacity() const { return sizeof buf_ - end_; }
  void commit(size_t n) { end_ += n; }

  // The next complete package (a view valid until the next call to write_space()).
  Next next(Package* out, RtdeError* err) {
    const size_t avail = end_ - begin_;
    if (avail < 2) return Next::kNeedMore;
    const uint16_t declared = static_cast<uint16_t>((buf_[begin_] << 8) | buf_[begin_ + 1]);
    if (declared < kHeaderBytes || declared > kMaxPackageBytes) {
      fail(err, 0, "package stream",
           "size: declared %u (valid: 3..%zu) after %llu bytes of good packages; the stream "
           "cannot be re-synchronised",
           declared, kMaxPackageBytes, static_cast<unsigned long long>(consumed_));
      return Next::kError;
    }
    if (avail < declared) return Next::kNeedMore;
    if (!parse_package(buf_ + begin_, declared, out, err)) return Next::kError;
    begin_ += declared;
    consumed_ += declared;
    return Next::kPackage;
  }

  void clear() { begin_ = end_ = 0; }

 private:
  void compact() {
    if (begin_ == 0) return;
    std::memmove(buf_, buf_ + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }

  uint8_t buf_[2 * kMaxPackageBytes];
  size_t begin_ = 0, end_ = 0;
  unsigned long long consumed_ = 0;
};

}  // namespace rtde
}  // namespace evade
