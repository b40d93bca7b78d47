// The generated policy this firmware is built with, under one name: `evade::firmware::policy`.
//
// The build chooses it (firmware/CMakeLists.txt, firmware/m7/CMakeLists.txt) by defining
// EVADE_FIRMWARE_POLICY_NS (the namespace evade-codegen used, e.g. evade_shipped_policy) and
// EVADE_FIRMWARE_POLICY_HEADER (its header, e.g. "evade_shipped_policy.hpp"). Binding at compile
// time keeps the call graph static (no function pointers) and the state statically sized.
#pragma once

#if !defined(EVADE_FIRMWARE_POLICY_NS) || !defined(EVADE_FIRMWARE_POLICY_HEADER)
#error "define EVADE_FIRMWARE_POLICY_NS and EVADE_FIRMWARE_POLICY_HEADER (docs/firmware.md)"
#endif

#include EVADE_FIRMWARE_POLICY_HEADER

namespace evade {
namespace firmware {
namespace policy = ::EVADE_FIRMWARE_POLICY_NS;
}  // namespace firmware
}  // namespace evade
