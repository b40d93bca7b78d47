#include "semihosting.hpp"

namespace evade {
namespace m7 {

namespace {

// A semihosting call: operation in r0, argument in r1, "bkpt 0xab" on M-profile.
int semihost_call(int op, const void* arg) {
  int result;
  asm volatile(
      "mov r0, %1\n"
      "mov r1, %2\n"
      "bkpt 0xab\n"
      "mov %0, r0\n"
      : "=r"(result)
      : "r"(op), "r"(arg)
      : "r0", "r1", "memory");
  return result;
}

constexpr int kSysWrite0 = 0x04;
constexpr int kSysExit = 0x18;
constexpr unsigned kAdpStoppedApplicationExit = 0x20026;  // normal exit
constexpr unsigned kAdpStoppedRunTimeError = 0x20023;

}  // namespace

void semihost_write(const char* text) {
  semihost_call(kSysWrite0, text);
}

void semihost_exit(bool ok) {
  // 32-bit Arm: the reason code itself is the argument.
  const unsigned reason = ok ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeError;
  semihost_call(kSysExit, reinterpret_cast<const void*>(reason));
  for (;;) {
  }
}

}  // namespace m7
}  // namespace evade
