// The perception packet: one obstacle measurement, sent by the perception system to evade-ur as
// one UDP datagram (docs/ur_rtde.md, "Perception packet"). Big-endian, 56 bytes:
//
//   offset  type     field
//   0       char[4]  magic "EVOB"
//   4       uint16   version (1)
//   6       uint16   size (56: the whole packet)
//   8       uint32   sequence number (increments by 1 per measurement; wraps)
//   12      uint32   flags (bit 0: obstacle seen; other bits 0)
//   16      uint64   capture time [ns], CLOCK_REALTIME of the perception host (PTP/NTP synced)
//   24      double   centre x [m], robot base frame
//   32      double   centre y [m]
//   40      double   centre z [m]
//   48      double   radius [m]
//
// The parser refuses a wrong magic, version or size, a datagram of another length, set reserved
// flag bits, non-finite values and radii outside (0, 2] m, naming the field and byte offset.
#pragma once

#include <cstddef>
#include <cstdint>

#include "evade/rtde/rtde_error.hpp"

namespace evade {
namespace rtde {

constexpr size_t kPerceptionPacketBytes = 56;
constexpr uint16_t kPerceptionPacketVersion = 1;
constexpr uint32_t kPerceptionFlagSeen = 1u;
constexpr double kPerceptionMaxRadius = 2.0;      // [m]
constexpr double kPerceptionMaxCoordinate = 100;  // [m]: anything farther is garbage

struct PerceptionPacket {
  uint32_t sequence = 0;
  uint32_t flags = kPerceptionFlagSeen;
  uint64_t capture_time_ns = 0;
  double centre[3] = {};
  double radius = 0;
};

size_t write_perception_packet(uint8_t* buf, size_t cap, const PerceptionPacket& p);
bool parse_perception_packet(const uint8_t* data, size_t size, PerceptionPacket* out,
                             RtdeError* err);

}  // namespace rtde
}  // namespace evade
