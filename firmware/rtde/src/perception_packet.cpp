#include "evade/rtde/perception_packet.hpp"

#include <cmath>
#include <cstring>

#include "evade/rtde/big_endian.hpp"

namespace evade {
namespace rtde {

namespace {
constexpr char kMagic[4] = {'E', 'V', 'O', 'B'};
constexpr const char* kWhere = "perception packet";
}  // namespace

size_t write_perception_packet(uint8_t* buf, size_t cap, const PerceptionPacket& p) {
  BeWriter w(buf, cap);
  w.bytes(kMagic, 4);
  w.u16(kPerceptionPacketVersion);
  w.u16(static_cast<uint16_t>(kPerceptionPacketBytes));
  w.u32(p.sequence);
  w.u32(p.flags);
  w.u64(p.capture_time_ns);
  for (double c : p.centre) w.f64(c);
  w.f64(p.radius);
  return w.overflow() ? 0 : w.size();
}

bool parse_perception_packet(const uint8_t* data, size_t size, PerceptionPacket* out,
                             RtdeError* err) {
  if (size != kPerceptionPacketBytes)
    return fail(err, 0, kWhere, "size: datagram of %zu bytes, expected %zu", size,
                kPerceptionPacketBytes);
  BeReader r(data, size);
  const uint8_t* magic = data;
  r.bytes(&magic, 4);
  if (std::memcmp(magic, kMagic, 4) != 0)
    return fail(err, 0, kWhere, "magic: bytes %02x %02x %02x %02x, expected \"EVOB\"", magic[0],
                magic[1], magic[2], magic[3]);
  uint16_t version = 0, declared = 0;
  r.u16(&version);
  if (version != kPerceptionPacketVersion)
    return fail(err, 4, kWhere, "version: %u, expected %u", version, kPerceptionPacketVersion);
  r.u16(&declared);
  if (declared != kPerceptionPacketBytes)
    return fail(err, 6, kWhere, "size: declared %u, expected %zu", declared,
                kPerceptionPacketBytes);
  PerceptionPacket p;
  r.u32(&p.sequence);
  r.u32(&p.flags);
  if ((p.flags & ~kPerceptionFlagSeen) != 0)
    return fail(err, 12, kWhere, "flags: 0x%08x has reserved bits set", p.flags);
  r.u64(&p.capture_time_ns);
  const char* axes[3] = {"centre x", "centre y", "centre z"};
  for (int a = 0; a < 3; ++a) {
    r.f64(&p.centre[a]);
    if (!std::isfinite(p.centre[a]) || std::fabs(p.centre[a]) > kPerceptionMaxCoordinate)
      return fail(err, static_cast<uint32_t>(24 + 8 * a), kWhere,
                  "%s: %g m is not a finite coordinate within +-%g m", axes[a], p.centre[a],
                  kPerceptionMaxCoordinate);
  }
  r.f64(&p.radius);
  if (!(p.radius > 0 && p.radius <= kPerceptionMaxRadius))
    return fail(err, 48, kWhere, "radius: %g m, expected (0, %g] m", p.radius,
                kPerceptionMaxRadius);
  *out = p;
  return true;
}

}  // namespace rtde
}  // namespace evade
