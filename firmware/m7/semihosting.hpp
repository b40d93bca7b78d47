// Arm semihosting (QEMU -semihosting-config enable=on): the target's console and exit status.
#pragma once

namespace evade {
namespace m7 {

void semihost_write(const char* text);     // SYS_WRITE0
[[noreturn]] void semihost_exit(bool ok);  // SYS_EXIT: QEMU exits with 0 if ok, else 1

}  // namespace m7
}  // namespace evade
