#include "evade/ur/obstacle_receiver.hpp"

namespace evade {
namespace ur {

ObstacleReceiver::ObstacleReceiver(const std::string& address, uint16_t port)
    : socket_(rtde::udp_bind(address, port)) {}

bool ObstacleReceiver::poll(uint32_t now_us) {
  while (true) {
    size_t n = 0;
    const rtde::IoStatus s = rtde::recv_datagram(socket_.fd(), buf_, sizeof buf_, &n);
    if (s != rtde::IoStatus::kOk) return true;
    if (n > sizeof buf_)  // MSG_TRUNC gave the real length: never parse past the buffer
      return rtde::fail(&error_, 0, "perception packet",
                        "size: datagram of %zu bytes, expected %zu", n,
                        rtde::kPerceptionPacketBytes);
    rtde::PerceptionPacket p;
    if (!rtde::parse_perception_packet(buf_, n, &p, &error_)) return false;
    // Sequence numbers wrap: "newer" is a forward distance below half the range.
    if (packets_ > 0 && static_cast<int32_t>(p.sequence - newest_.sequence) <= 0) {
      ++out_of_order_;
      continue;
    }
    newest_ = p;
    arrival_us_ = now_us;
    ++packets_;
  }
}

}  // namespace ur
}  // namespace evade
