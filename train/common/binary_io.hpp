// Minimal binary serialisation for checkpoints: trivially copyable values and arrays appended to
// a byte buffer, read back with bounds checks. Checkpoints are machine-specific (native byte
// order and layout); the exported model file is the portable artefact.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace evade {

class BinaryWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable<T>::value, "put() takes trivially copyable values");
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <class T>
  void put_array(const T* data, size_t n) {
    static_assert(std::is_trivially_copyable<T>::value,
                  "put_array() takes trivially copyable values");
    put<uint64_t>(n);
    const auto* p = reinterpret_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + n * sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put_array(v.data(), v.size());
  }
  void put_string(const std::string& s) { put_array(s.data(), s.size()); }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

class BinaryReader {
 public:
  BinaryReader(const uint8_t* data, size_t size, std::string source)
      : data_(data), size_(size), source_(std::move(source)) {}
  // Overwrites *out (for types without a default constructor).
  template <class T>
  void get_into(T* out) {
    static_assert(std::is_trivially_copyable<T>::value,
                  "get_into() takes trivially copyable values");
    copy_out(out, sizeof(T));
  }
  template <class T>
  T get() {
    T v;
    copy_out(&v, sizeof(T));
    return v;
  }
  template <class T>
  void get_array(T* out, size_t expected) {
    const uint64_t n = get<uint64_t>();
    if (n != expected)
      throw std::runtime_error(source_ + ": array of " + std::to_string(n) + " values at offset " +
                               std::to_string(pos_) + ", expected " + std::to_string(expected));
    copy_out(out, n * sizeof(T));
  }
  template <class T>
  std::vector<T> get_vector() {
    const uint64_t n = get<uint64_t>();
    if (n > (size_ - pos_) / sizeof(T))
      throw std::runtime_error(source_ + ": truncated array at offset " + std::to_string(pos_));
    std::vector<T> v(n);
    copy_out(v.data(), n * sizeof(T));
    return v;
  }
  std::string get_string() {
    const std::vector<char> c = get_vector<char>();
    return std::string(c.begin(), c.end());
  }
  // A fixed-size C array written with put() (e.g. double[3]).
  template <class T>
  void get_array_fixed(T* out, size_t n) {
    copy_out(out, n * sizeof(T));
  }
  bool at_end() const { return pos_ == size_; }

 private:
  void copy_out(void* out, size_t n) {
    // An empty vector's data() may be null, and memcpy's pointers must never be null.
    if (n == 0) return;
    if (n > size_ - pos_)
      throw std::runtime_error(source_ + ": truncated at offset " + std::to_string(pos_) +
                               " (need " + std::to_string(n) + " bytes)");
    std::memcpy(out, data_ + pos_, n);
    pos_ += n;
  }
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  std::string source_;
};

}  // namespace evade
