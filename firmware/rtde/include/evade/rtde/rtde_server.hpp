// RtdeServer: the controller side of RTDE protocol 2, for a simulated robot (evade-ursim) and
// for tests. The owner registers the variables it offers (outputs it writes, inputs clients
// write), then drives the server from its own loop: poll() accepts connections, answers set-up
// requests and applies input packages; publish() sends the due output recipes at each tick of
// the controller's cycle.
//
// As a UR controller: any number of clients, but an input variable belongs to the first client
// that sets it up until that client disconnects (others get IN_USE); a name not offered is
// NOT_FOUND; output frequencies above the controller's rate are refused (recipe id 0). A
// malformed package gets a TEXT_MESSAGE (level error) naming field and offset, and the server
// closes that connection; the others carry on.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "evade/rtde/package_stream.hpp"
#include "evade/rtde/rtde_package.hpp"
#include "evade/rtde/socket.hpp"

namespace evade {
namespace rtde {

class RtdeServer {
 public:
  struct Options {
    std::string address = "127.0.0.1";
    uint16_t port = 30004;           // 0: the system picks (port() says which)
    double cycle_frequency = 500.0;  // [Hz] the controller's cycle (e-Series)
    ControllerVersion version = {5, 11, 0, 0};
  };

  explicit RtdeServer(const Options& options);
  ~RtdeServer();
  uint16_t port() const { return port_; }

  int add_output(const char* name, FieldType type);
  int add_input(const char* name, FieldType type);
  FieldValue& output(int var) { return vars_[var].value; }
  const FieldValue& input(int var) const { return vars_[var].value; }
  // Input packages that wrote this variable so far (for watchdogs), and whether a client holds it.
  uint64_t input_updates(int var) const { return vars_[var].updates; }
  bool input_held(int var) const { return vars_[var].owner != 0; }

  // Serves the sockets: waits up to timeout_ms for activity, then handles all of it.
  void poll(int timeout_ms);
  // Sends the output recipes due at controller tick `tick` (tick * cycle period since start).
  void publish(uint64_t tick);
  // Sends every output recipe of every started client now (lockstep stepping).
  void publish_all();

  int clients() const { return static_cast<int>(sessions_.size()); }
  int started_clients() const;
  // Connections closed for a malformed package, and the last such message.
  int refused_packages() const { return refused_; }
  const std::string& last_refusal() const { return last_refusal_; }

 private:
  struct Variable {
    std::string name;
    FieldType type;
    bool is_input;
    FieldValue value;
    uint64_t updates = 0;
    int owner = 0;  // session id holding an input, 0: free
  };
  struct OutputRecipe {
    Recipe recipe;
    std::vector<int> vars;
    uint64_t period_ticks;
  };
  struct InputRecipe {
    Recipe recipe;
    std::vector<int> vars;
  };
  struct Session {
    int id;
    Socket socket;
    PackageStream stream;
    bool started = false;
    std::vector<OutputRecipe> outputs;
    std::vector<InputRecipe> inputs;
  };

  int find(const char* name) const;
  // False: the session must be closed (malformed package, or the peer went away).
  bool serve(Session& s);
  bool handle(Session& s, const Package& p);
  bool send(Session& s, size_t n);
  bool send_recipe(Session& s, const OutputRecipe& r);
  void refuse(Session& s, const RtdeError& err);
  void close_session(size_t index);

  Options options_;
  Socket listener_;
  uint16_t port_ = 0;
  std::vector<Variable> vars_;
  std::vector<std::unique_ptr<Session>> sessions_;
  int next_session_id_ = 1;
  uint8_t out_[kMaxPackageBytes];
  RecipeValues scratch_;
  int refused_ = 0;
  std::string last_refusal_;
};

}  // namespace rtde
}  // namespace evade
