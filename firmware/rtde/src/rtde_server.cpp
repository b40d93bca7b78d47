#include "evade/rtde/rtde_server.hpp"

#include <poll.h>

#include <cmath>
#include <cstring>

namespace evade {
namespace rtde {

RtdeServer::RtdeServer(const Options& options) : options_(options) {
  listener_ = tcp_listen(options.address, options.port);
  port_ = local_port(listener_);
}

RtdeServer::~RtdeServer() = default;

int RtdeServer::add_output(const char* name, FieldType type) {
  vars_.push_back(Variable{name, type, false, FieldValue{}, 0, 0});
  return static_cast<int>(vars_.size()) - 1;
}

int RtdeServer::add_input(const char* name, FieldType type) {
  vars_.push_back(Variable{name, type, true, FieldValue{}, 0, 0});
  return static_cast<int>(vars_.size()) - 1;
}

int RtdeServer::find(const char* name) const {
  for (size_t i = 0; i < vars_.size(); ++i)
    if (vars_[i].name == name) return static_cast<int>(i);
  return -1;
}

int RtdeServer::started_clients() const {
  int n = 0;
  for (const auto& s : sessions_) n += s->started;
  return n;
}

void RtdeServer::poll(int timeout_ms) {
  std::vector<pollfd> fds;
  fds.push_back({listener_.fd(), POLLIN, 0});
  for (const auto& s : sessions_) fds.push_back({s->socket.fd(), POLLIN, 0});
  if (::poll(fds.data(), fds.size(), timeout_ms) <= 0) return;
  for (size_t i = sessions_.size(); i-- > 0;)
    if ((fds[i + 1].revents & (POLLIN | POLLHUP | POLLERR)) && !serve(*sessions_[i]))
      close_session(i);
  if (fds[0].revents & POLLIN) {
    while (true) {
      Socket c = tcp_accept(listener_);
      if (!c.open()) break;
      auto s = std::make_unique<Session>();
      s->id = next_session_id_++;
      s->socket = std::move(c);
      sessions_.push_back(std::move(s));
    }
  }
}

void RtdeServer::close_session(size_t index) {
  const int id = sessions_[index]->id;
  for (Variable& v : vars_)
    if (v.owner == id) v.owner = 0;  // its inputs are free again
  sessions_.erase(sessions_.begin() + static_cast<long>(index));
}

bool RtdeServer::serve(Session& s) {
  size_t n = 0;
  const IoStatus io =
      read_some(s.socket.fd(), s.stream.write_space(), s.stream.write_capacity(), &n);
  if (io == IoStatus::kWouldBlock) return true;
  if (io != IoStatus::kOk) return false;
  s.stream.commit(n);
  RtdeError err;
  while (true) {
    Package p;
    const PackageStream::Next next = s.stream.next(&p, &err);
    if (next == PackageStream::Next::kNeedMore) return true;
    if (next == PackageStream::Next::kError || !handle(s, p)) {
      if (next == PackageStream::Next::kError) refuse(s, err);
      return false;
    }
  }
}

void RtdeServer::refuse(Session& s, const RtdeError& err) {
  ++refused_;
  last_refusal_ = err.message;
  char msg[kMaxTextBytes + 1];
  std::snprintf(msg, sizeof msg, "%s", err.message);
  const size_t n = write_text_message(out_, sizeof out_, msg, "RTDE", TextLevel::kError);
  if (n > 0) write_all(s.socket.fd(), out_, n, 100);
}

bool RtdeServer::send(Session& s, size_t n) {
  return n > 0 && write_all(s.socket.fd(), out_, n, 200) == IoStatus::kOk;
}

bool RtdeServer::handle(Session& s, const Package& p) {
  RtdeError err;
  switch (static_cast<PackageType>(p.type)) {
    case PackageType::kRequestProtocolVersion: {
      uint16_t version;
      if (!parse_protocol_version_request(p, &version, &err)) break;
      return send(s, write_accepted(out_, sizeof out_, PackageType::kRequestProtocolVersion,
                                    version == kProtocolVersion));
    }
    case PackageType::kGetUrcontrolVersion:
      if (p.payload_size != 0) {
        fail(&err, kHeaderBytes, "GET_URCONTROL_VERSION", "%zu bytes of payload, expected none",
             p.payload_size);
        break;
      }
      return send(s, write_controller_version(out_, sizeof out_, options_.version));
    case PackageType::kSetupOutputs: {
      OutputRecipe r;
      double frequency;
      if (!parse_setup_outputs_request(p, &frequency, &r.recipe.variables, &err)) break;
      bool ok = !s.started && frequency <= options_.cycle_frequency &&
                s.outputs.size() + s.inputs.size() < static_cast<size_t>(kMaxRecipes);
      for (int i = 0; i < r.recipe.variables.count; ++i) {
        const int v = find(r.recipe.variables.names[i]);
        const bool found = v >= 0 && !vars_[v].is_input;
        r.recipe.types[i] = found ? vars_[v].type : FieldType::kNotFound;
        if (!found) ok = false;
        r.vars.push_back(v);
        if (found) r.recipe.payload_bytes += field_bytes(vars_[v].type);
      }
      r.recipe.id = ok ? static_cast<uint8_t>(s.outputs.size() + s.inputs.size() + 1) : 0;
      r.period_ticks = static_cast<uint64_t>(
          std::max(1.0, std::round(options_.cycle_frequency / std::max(frequency, 1e-9))));
      if (!send(s, write_setup_reply(out_, sizeof out_, PackageType::kSetupOutputs, r.recipe)))
        return false;
      if (ok) s.outputs.push_back(std::move(r));
      return true;
    }
    case PackageType::kSetupInputs: {
      InputRecipe r;
      if (!parse_setup_inputs_request(p, &r.recipe.variables, &err)) break;
      bool ok = !s.started && s.outputs.size() + s.inputs.size() < static_cast<size_t>(kMaxRecipes);
      for (int i = 0; i < r.recipe.variables.count; ++i) {
        const int v = find(r.recipe.variables.names[i]);
        FieldType t = FieldType::kNotFound;
        if (v >= 0 && vars_[v].is_input)
          t = vars_[v].owner != 0 && vars_[v].owner != s.id ? FieldType::kInUse : vars_[v].type;
        r.recipe.types[i] = t;
        if (!field_is_value(t)) ok = false;
        r.vars.push_back(v);
        if (field_is_value(t)) r.recipe.payload_bytes += field_bytes(t);
      }
      r.recipe.id = ok ? static_cast<uint8_t>(s.outputs.size() + s.inputs.size() + 1) : 0;
      if (!send(s, write_setup_reply(out_, sizeof out_, PackageType::kSetupInputs, r.recipe)))
        return false;
      if (ok) {
        for (int v : r.vars) vars_[v].owner = s.id;
        s.inputs.push_back(std::move(r));
      }
      return true;
    }
    case PackageType::kStart:
    case PackageType::kPause: {
      if (p.payload_size != 0) {
        fail(&err, kHeaderBytes, package_type_name(p.type), "%zu bytes of payload, expected none",
             p.payload_size);
        break;
      }
      const bool start = p.type == static_cast<uint8_t>(PackageType::kStart);
      const bool accepted = !start || !s.outputs.empty() || !s.inputs.empty();
      if (accepted) s.started = start;
      return send(s, write_accepted(out_, sizeof out_, static_cast<PackageType>(p.type), accepted));
    }
    case PackageType::kDataPackage: {
      uint8_t id;
      if (!peek_recipe_id(p, &id, &err)) break;
      const InputRecipe* r = nullptr;
      for (const InputRecipe& in : s.inputs)
        if (in.recipe.id == id) r = &in;
      if (!r) {
        fail(&err, kHeaderBytes, "DATA_PACKAGE", "recipe id: %u is no input recipe of this client",
             id);
        break;
      }
      if (!parse_data_package(p, r->recipe, &scratch_, &err)) break;
      for (size_t i = 0; i < r->vars.size(); ++i) {
        Variable& v = vars_[r->vars[i]];
        v.value = scratch_.values[i];
        ++v.updates;
      }
      return true;
    }
    case PackageType::kTextMessage: {
      TextMessage m;
      if (!parse_text_message(p, &m, &err)) break;
      return true;
    }
    default:
      fail(&err, 2, "package", "type: %u is not an RTDE package type", p.type);
      break;
  }
  refuse(s, err);
  return false;
}

bool RtdeServer::send_recipe(Session& s, const OutputRecipe& r) {
  scratch_.recipe_id = r.recipe.id;
  for (size_t i = 0; i < r.vars.size(); ++i) scratch_.values[i] = vars_[r.vars[i]].value;
  return send(s, write_data_package(out_, sizeof out_, r.recipe, scratch_));
}

void RtdeServer::publish(uint64_t tick) {
  for (size_t i = sessions_.size(); i-- > 0;) {
    Session& s = *sessions_[i];
    if (!s.started) continue;
    bool ok = true;
    for (const OutputRecipe& r : s.outputs)
      if (tick % r.period_ticks == 0) ok = ok && send_recipe(s, r);
    if (!ok) close_session(i);
  }
}

void RtdeServer::publish_all() {
  for (size_t i = sessions_.size(); i-- > 0;) {
    Session& s = *sessions_[i];
    if (!s.started) continue;
    bool ok = true;
    for (const OutputRecipe& r : s.outputs) ok = ok && send_recipe(s, r);
    if (!ok) close_session(i);
  }
}

}  // namespace rtde
}  // namespace evade
