// ScriptListener: evade-ursim's secondary client interface (TCP 30002 on a UR controller). A
// client connects, sends a URScript program as text and closes; the program is then handed over
// whole. Programs over kMaxProgramBytes are refused (the connection is closed).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "evade/rtde/socket.hpp"

namespace evade {
namespace ursim {

class ScriptListener {
 public:
  static constexpr size_t kMaxProgramBytes = 65536;

  ScriptListener(const std::string& address, uint16_t port);
  uint16_t port() const { return rtde::local_port(listener_); }

  // Serves the sockets without blocking; true when a complete program arrived (*program, the
  // text) or one was refused (*refusal says why, *program empty).
  bool poll(std::string* program, std::string* refusal);

 private:
  struct Connection {
    rtde::Socket socket;
    std::string text;
  };
  rtde::Socket listener_;
  std::vector<Connection> connections_;
};

}  // namespace ursim
}  // namespace evade
