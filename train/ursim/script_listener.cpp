#include "ursim/script_listener.hpp"

namespace evade {
namespace ursim {

ScriptListener::ScriptListener(const std::string& address, uint16_t port)
    : listener_(rtde::tcp_listen(address, port)) {}

bool ScriptListener::poll(std::string* program, std::string* refusal) {
  while (true) {
    rtde::Socket c = rtde::tcp_accept(listener_);
    if (!c.open()) break;
    connections_.push_back(Connection{std::move(c), {}});
  }
  for (size_t i = 0; i < connections_.size(); ++i) {
    Connection& c = connections_[i];
    uint8_t buf[4096];
    while (true) {
      size_t n = 0;
      const rtde::IoStatus s = rtde::read_some(c.socket.fd(), buf, sizeof buf, &n);
      if (s == rtde::IoStatus::kOk) {
        c.text.append(reinterpret_cast<const char*>(buf), n);
        if (c.text.size() > kMaxProgramBytes) {
          *refusal = "program of more than " + std::to_string(kMaxProgramBytes) + " bytes";
          program->clear();
          connections_.erase(connections_.begin() + static_cast<long>(i));
          return true;
        }
        continue;
      }
      if (s == rtde::IoStatus::kWouldBlock) break;
      // The client closed: the program is complete.
      *program = std::move(c.text);
      refusal->clear();
      connections_.erase(connections_.begin() + static_cast<long>(i));
      if (program->empty()) return false;
      return true;
    }
  }
  return false;
}

}  // namespace ursim
}  // namespace evade
