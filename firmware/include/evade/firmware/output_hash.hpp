// FNV-1a (64 bit) over output bits: how host and target show that they computed the same bits.
#pragma once

#include <cstdint>
#include <cstring>

#include "evade/firmware/firmware.hpp"

namespace evade {
namespace firmware {

constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ull;

inline uint64_t hash_u32(uint64_t h, uint32_t v) {
  for (int b = 0; b < 4; ++b) {
    h ^= (v >> (8 * b)) & 0xffu;
    h *= 0x100000001b3ull;
  }
  return h;
}

inline uint64_t hash_float(uint64_t h, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return hash_u32(h, bits);
}

// Everything a cycle decided: command, the policy's proposal, source, reason, flags, clearance,
// and with the safety filter its command and flags (without it the hash is what it always was).
inline uint64_t hash_cycle_output(uint64_t h, const CycleOutput& out) {
  for (float v : out.qdot) h = hash_float(h, v);
  for (float v : out.policy_qdot) h = hash_float(h, v);
  h = hash_u32(h, static_cast<uint32_t>(out.source));
  h = hash_u32(h, static_cast<uint32_t>(out.reason));
  h = hash_u32(h, out.flags);
  h = hash_float(h, out.clearance);
  if (out.filtered) {
    for (float v : out.filter_qdot) h = hash_float(h, v);
    h = hash_u32(h, out.filter_flags);
  }
  return h;
}

}  // namespace firmware
}  // namespace evade
