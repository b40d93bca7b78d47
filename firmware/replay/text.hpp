// Minimal text formatting into a fixed buffer (no printf on the target: it would pull in the
// heap-using parts of the C library).
#pragma once

#include <cstdint>

namespace evade {
namespace firmware {

class Text {
 public:
  Text& str(const char* s) {
    while (*s && len_ + 1 < kCapacity) buf_[len_++] = *s++;
    buf_[len_] = '\0';
    return *this;
  }
  Text& dec(uint32_t v) {
    char digits[11];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    char s[12];
    for (int i = 0; i < n; ++i) s[i] = digits[n - 1 - i];
    s[n] = '\0';
    return str(s);
  }
  Text& hex64(uint64_t v) {
    char s[17];
    for (int i = 0; i < 16; ++i) s[i] = "0123456789abcdef"[(v >> (60 - 4 * i)) & 0xfu];
    s[16] = '\0';
    return str(s);
  }
  const char* c_str() const { return buf_; }

 private:
  static constexpr int kCapacity = 256;
  char buf_[kCapacity] = {};
  int len_ = 0;
};

}  // namespace firmware
}  // namespace evade
