// The big-endian (network order) codec of RTDE and the perception packet, written once.
//
// BeWriter appends to a caller-owned buffer and BeReader reads from a caller-owned span; neither
// allocates. Both check every access against the span: a write that does not fit sets
// overflow() and writes nothing more, a read past the end returns false and leaves the cursor
// where it was, so a parser can name the field and the byte offset that did not fit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace evade {
namespace rtde {

class BeWriter {
 public:
  BeWriter(uint8_t* buf, size_t capacity) : buf_(buf), cap_(capacity) {}

  void u8(uint8_t v) { put(v, 1); }
  void u16(uint16_t v) { put(v, 2); }
  void u32(uint32_t v) { put(v, 4); }
  void u64(uint64_t v) { put(v, 8); }
  void i32(int32_t v) { put(static_cast<uint32_t>(v), 4); }
  void f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    put(bits, 8);
  }
  void bytes(const void* data, size_t n) {
    if (!fits(n)) return;
    if (n > 0) std::memcpy(buf_ + pos_, data, n);
    pos_ += n;
  }
  // Overwrites a 16-bit field written earlier (the package size, known only at the end).
  void patch_u16(size_t at, uint16_t v) {
    if (at + 2 > pos_) {
      overflow_ = true;
      return;
    }
    buf_[at] = static_cast<uint8_t>(v >> 8);
    buf_[at + 1] = static_cast<uint8_t>(v);
  }

  size_t size() const { return pos_; }
  bool overflow() const { return overflow_; }

 private:
  bool fits(size_t n) {
    if (overflow_ || n > cap_ - pos_) {
      overflow_ = true;
      return false;
    }
    return true;
  }
  void put(uint64_t v, size_t n) {
    if (!fits(n)) return;
    for (size_t i = 0; i < n; ++i) buf_[pos_ + i] = static_cast<uint8_t>(v >> (8 * (n - 1 - i)));
    pos_ += n;
  }

  uint8_t* buf_;
  size_t cap_;
  size_t pos_ = 0;
  bool overflow_ = false;
};

class BeReader {
 public:
  BeReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  bool u8(uint8_t* v) { return get(v, 1); }
  bool u16(uint16_t* v) { return get(v, 2); }
  bool u32(uint32_t* v) { return get(v, 4); }
  bool u64(uint64_t* v) { return get(v, 8); }
  bool i32(int32_t* v) {
    uint32_t u;
    if (!get(&u, 4)) return false;
    *v = static_cast<int32_t>(u);
    return true;
  }
  bool f64(double* v) {
    uint64_t bits;
    if (!get(&bits, 8)) return false;
    std::memcpy(v, &bits, sizeof bits);
    return true;
  }
  // A view of the next n bytes (not copied).
  bool bytes(const uint8_t** out, size_t n) {
    if (n > remaining()) return false;
    *out = data_ + pos_;
    pos_ += n;
    return true;
  }

  size_t offset() const { return pos_; }
  size_t remaining() const { return size_ - pos_; }

 private:
  template <class T>
  bool get(T* v, size_t n) {
    if (n > remaining()) return false;
    uint64_t acc = 0;
    for (size_t i = 0; i < n; ++i) acc = (acc << 8) | data_[pos_ + i];
    *v = static_cast<T>(acc);
    pos_ += n;
    return true;
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace rtde
}  // namespace evade
