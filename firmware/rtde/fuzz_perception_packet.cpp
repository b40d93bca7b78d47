// libFuzzer target: no datagram may crash or read out of bounds in the perception packet
// parser, refusals say why, and an accepted packet is written back byte for byte.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "evade/rtde/perception_packet.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace evade::rtde;
  PerceptionPacket p;
  RtdeError err;
  if (!parse_perception_packet(data, size, &p, &err)) {
    if (err.message[0] == '\0') std::abort();
    return 0;
  }
  uint8_t out[kPerceptionPacketBytes];
  if (write_perception_packet(out, sizeof out, p) != size) std::abort();
  if (std::memcmp(out, data, size) != 0) std::abort();
  return 0;
}
