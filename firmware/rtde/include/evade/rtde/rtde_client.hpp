// RtdeClient: the client side of RTDE protocol 2 over TCP (Universal Robots' RTDE guide).
//
// Set-up (connect, negotiate, controller version, recipes, start) throws RtdeSetupError with a
// message that names what was refused: the address, the protocol version, a NOT_FOUND or
// IN_USE variable. After start() the per-cycle calls receive_state() and send_inputs() use the
// fixed buffers sized here and return a status; they never allocate. Text messages the
// controller sends in between are kept (the newest) and counted.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "evade/rtde/package_stream.hpp"
#include "evade/rtde/rtde_package.hpp"
#include "evade/rtde/socket.hpp"

namespace evade {
namespace rtde {

class RtdeSetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RtdeClient {
 public:
  enum class Status { kOk, kTimeout, kClosed, kError };

  // Connects (TCP_NODELAY) within timeout_ms; replies during set-up must come within it too.
  void connect(const std::string& host, uint16_t port, int timeout_ms);
  // REQUEST_PROTOCOL_VERSION; throws if the controller refuses it.
  void negotiate_protocol(uint16_t version = kProtocolVersion);
  ControllerVersion controller_version();
  // CONTROL_PACKAGE_SETUP_OUTPUTS of comma-separated names at `frequency` Hz. Throws naming
  // every NOT_FOUND variable, or if the controller gives recipe id 0.
  const Recipe& setup_outputs(double frequency, const std::string& names);
  // CONTROL_PACKAGE_SETUP_INPUTS; throws naming every IN_USE or NOT_FOUND variable.
  const Recipe& setup_inputs(const std::string& names);
  void start();
  void pause();  // stops the data stream (set-up calls then work again)
  void close() { socket_.close(); }

  // Waits up to timeout_ms for data packages, then reads everything queued and keeps the
  // newest (a client that fell behind gets several at once). *packages: how many arrived.
  Status receive_state(int timeout_ms, RecipeValues* newest, int* packages, RtdeError* err);
  // One data package of the input recipe.
  Status send_inputs(const RecipeValues& values, RtdeError* err);

  const Recipe& output_recipe() const { return outputs_; }
  const Recipe& input_recipe() const { return inputs_; }
  const TextMessage& last_text() const { return last_text_; }
  int text_count() const { return text_count_; }
  const std::string& endpoint() const { return endpoint_; }

 private:
  // Sends a set-up request and waits for the package of `reply` type (text messages skipped).
  Package request(const uint8_t* data, size_t n, PackageType reply);
  Status fill(int timeout_ms, RtdeError* err);
  const Recipe& setup(PackageType type, const std::string& names, double frequency, Recipe* recipe);
  [[noreturn]] void refuse(const std::string& what) const;

  Socket socket_;
  std::string endpoint_;
  int timeout_ms_ = 1000;
  PackageStream stream_;
  uint8_t out_[kMaxPackageBytes];
  Recipe outputs_, inputs_;
  TextMessage last_text_;
  int text_count_ = 0;
};

}  // namespace rtde
}  // namespace evade
