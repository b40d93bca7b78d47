// RtdeError: why bytes from the network (an RTDE package, a perception packet) were refused.
// Its message reads "<package>: <field>: <problem> (at byte offset N)", the offset counted from
// the package's first byte, in the style of ModelFileError. A fixed buffer filled with
// snprintf, so refusing a package in the control loop allocates nothing.
#pragma once

#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>

namespace evade {
namespace rtde {

struct RtdeError {
  static constexpr uint32_t kNoOffset = 0xffffffffu;
  char message[224] = {};
  uint32_t offset = kNoOffset;
};

// Fills `err` (if not null) and returns false, so parsers can `return fail(...)`.
#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
inline bool
fail(RtdeError* err, uint32_t offset, const char* where, const char* fmt, ...) {
  if (!err) return false;
  err->offset = offset;
  int n = std::snprintf(err->message, sizeof err->message, "%s: ", where);
  if (n < 0) n = 0;
  const size_t used = static_cast<size_t>(n) < sizeof err->message ? static_cast<size_t>(n)
                                                                   : sizeof err->message - 1;
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(err->message + used, sizeof err->message - used, fmt, args);
  va_end(args);
  if (offset != RtdeError::kNoOffset) {
    size_t len = 0;
    while (len < sizeof err->message && err->message[len] != '\0') ++len;
    std::snprintf(err->message + len, sizeof err->message - len, " (at byte offset %u)", offset);
  }
  return false;
}

}  // namespace rtde
}  // namespace evade
