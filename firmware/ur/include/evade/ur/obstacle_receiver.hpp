// ObstacleReceiver: the perception system's UDP datagrams (perception_packet.hpp) on a bound
// port. poll() drains the socket and keeps the newest valid measurement by sequence number; a
// malformed datagram is kept as an error for the caller to act on (evade-ur stops the robot).
// Fixed buffers only: safe in the control loop.
#pragma once

#include <cstdint>
#include <string>

#include "evade/rtde/perception_packet.hpp"
#include "evade/rtde/socket.hpp"

namespace evade {
namespace ur {

class ObstacleReceiver {
 public:
  // Binds address:port (port 0: the system picks, see port()). Throws naming the address.
  ObstacleReceiver(const std::string& address, uint16_t port);
  uint16_t port() const { return rtde::local_port(socket_); }
  int fd() const { return socket_.fd(); }

  // Reads every queued datagram. False if one was malformed (error() says why); the valid ones
  // before it still count. now_us: the caller's clock, recorded as the arrival time.
  bool poll(uint32_t now_us);

  bool has_packet() const { return packets_ > 0; }
  const rtde::PerceptionPacket& newest() const { return newest_; }
  uint32_t arrival_us() const { return arrival_us_; }  // of the newest packet
  uint64_t packets() const { return packets_; }
  uint64_t out_of_order() const { return out_of_order_; }  // older than the newest: dropped
  const rtde::RtdeError& error() const { return error_; }

 private:
  rtde::Socket socket_;
  uint8_t buf_[512];
  rtde::PerceptionPacket newest_;
  uint32_t arrival_us_ = 0;
  uint64_t packets_ = 0, out_of_order_ = 0;
  rtde::RtdeError error_;
};

}  // namespace ur
}  // namespace evade
