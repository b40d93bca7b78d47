#include "evade/rtde/rtde_client.hpp"

#include <chrono>

namespace evade {
namespace rtde {

namespace {
int ms_until(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                        deadline - std::chrono::steady_clock::now())
                        .count();
  return left > 0 ? static_cast<int>(left) : 0;
}
}  // namespace

void RtdeClient::refuse(const std::string& what) const {
  throw RtdeSetupError("RTDE " + endpoint_ + ": " + what);
}

void RtdeClient::connect(const std::string& host, uint16_t port, int timeout_ms) {
  endpoint_ = host + ":" + std::to_string(port);
  timeout_ms_ = timeout_ms;
  stream_.clear();
  try {
    socket_ = tcp_connect(host, port, timeout_ms);
  } catch (const std::runtime_error& e) {
    throw RtdeSetupError(std::string("RTDE ") + e.what());
  }
}

RtdeClient::Status RtdeClient::fill(int timeout_ms, RtdeError* err) {
  if (!socket_.open()) {
    fail(err, RtdeError::kNoOffset, "connection", "not connected");
    return Status::kClosed;
  }
  if (!wait_readable(socket_.fd(), timeout_ms)) return Status::kTimeout;
  size_t n = 0;
  uint8_t* space = stream_.write_space();
  const IoStatus s = read_some(socket_.fd(), space, stream_.write_capacity(), &n);
  if (s == IoStatus::kOk) {
    stream_.commit(n);
    return Status::kOk;
  }
  if (s == IoStatus::kWouldBlock) return Status::kTimeout;
  fail(err, RtdeError::kNoOffset, "connection",
       s == IoStatus::kClosed ? "closed by the controller" : "read error");
  return s == IoStatus::kClosed ? Status::kClosed : Status::kError;
}

Package RtdeClient::request(const uint8_t* data, size_t n, PackageType reply) {
  const char* name = package_type_name(static_cast<uint8_t>(reply));
  if (n == 0) refuse(std::string(name) + ": request does not fit the package limit");
  if (write_all(socket_.fd(), data, n, timeout_ms_) != IoStatus::kOk)
    refuse(std::string(name) + ": cannot send the request");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms_);
  RtdeError err;
  while (true) {
    Package p;
    const PackageStream::Next next = stream_.next(&p, &err);
    if (next == PackageStream::Next::kError) refuse(err.message);
    if (next == PackageStream::Next::kPackage) {
      if (p.type == static_cast<uint8_t>(PackageType::kTextMessage)) {
        if (parse_text_message(p, &last_text_, &err)) ++text_count_;
        continue;
      }
      if (p.type == static_cast<uint8_t>(PackageType::kDataPackage)) continue;  // stale stream
      if (p.type != static_cast<uint8_t>(reply))
        refuse(std::string(name) + ": the controller answered with package type " +
               std::to_string(p.type) + " (" + package_type_name(p.type) + ")");
      return p;
    }
    const Status s = fill(ms_until(deadline), &err);
    if (s == Status::kTimeout)
      refuse(std::string(name) + ": no answer within " + std::to_string(timeout_ms_) + " ms");
    if (s != Status::kOk) refuse(std::string(name) + ": " + err.message);
  }
}

void RtdeClient::negotiate_protocol(uint16_t version) {
  const Package p = request(out_, write_protocol_version_request(out_, sizeof out_, version),
                            PackageType::kRequestProtocolVersion);
  bool accepted = false;
  RtdeError err;
  if (!parse_accepted(p, &accepted, &err)) refuse(err.message);
  if (!accepted)
    refuse("the controller refused RTDE protocol version " + std::to_string(version) +
           " (protocol 2 needs PolyScope 3.5 / 5.0 or newer)");
}

ControllerVersion RtdeClient::controller_version() {
  const Package p = request(out_, write_empty(out_, sizeof out_, PackageType::kGetUrcontrolVersion),
                            PackageType::kGetUrcontrolVersion);
  ControllerVersion v;
  RtdeError err;
  if (!parse_controller_version(p, &v, &err)) refuse(err.message);
  return v;
}

const Recipe& RtdeClient::setup(PackageType type, const std::string& names, double frequency,
                                Recipe* recipe) {
  const char* where = package_type_name(static_cast<uint8_t>(type));
  RtdeError err;
  *recipe = Recipe();
  if (!parse_variable_names(names.data(), names.size(), where, 0, &recipe->variables, &err))
    refuse(err.message);
  const size_t n =
      type == PackageType::kSetupOutputs
          ? write_setup_outputs_request(out_, sizeof out_, frequency, recipe->variables)
          : write_setup_inputs_request(out_, sizeof out_, recipe->variables);
  const Package p = request(out_, n, type);
  if (!parse_setup_reply(p, recipe, &err)) refuse(err.message);
  std::string bad;
  for (int i = 0; i < recipe->variables.count; ++i) {
    if (field_is_value(recipe->types[i])) continue;
    bad += std::string(bad.empty() ? "" : ", ") + recipe->variables.names[i] + " is " +
           field_type_name(recipe->types[i]);
  }
  if (!bad.empty())
    refuse(std::string(where) + ": " + bad +
           (type == PackageType::kSetupInputs ? " (IN_USE: another RTDE client holds it)" : ""));
  if (recipe->id == 0) refuse(std::string(where) + ": the controller gave recipe id 0 (refused)");
  return *recipe;
}

const Recipe& RtdeClient::setup_outputs(double frequency, const std::string& names) {
  return setup(PackageType::kSetupOutputs, names, frequency, &outputs_);
}

const Recipe& RtdeClient::setup_inputs(const std::string& names) {
  return setup(PackageType::kSetupInputs, names, 0, &inputs_);
}

void RtdeClient::start() {
  const Package p =
      request(out_, write_empty(out_, sizeof out_, PackageType::kStart), PackageType::kStart);
  bool accepted = false;
  RtdeError err;
  if (!parse_accepted(p, &accepted, &err)) refuse(err.message);
  if (!accepted) refuse("CONTROL_PACKAGE_START: refused by the controller");
}

void RtdeClient::pause() {
  const Package p =
      request(out_, write_empty(out_, sizeof out_, PackageType::kPause), PackageType::kPause);
  bool accepted = false;
  RtdeError err;
  if (!parse_accepted(p, &accepted, &err)) refuse(err.message);
  if (!accepted) refuse("CONTROL_PACKAGE_PAUSE: refused by the controller");
}

RtdeClient::Status RtdeClient::receive_state(int timeout_ms, RecipeValues* newest, int* packages,
                                             RtdeError* err) {
  *packages = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  bool waiting = true;
  while (true) {
    Package p;
    const PackageStream::Next next = stream_.next(&p, err);
    if (next == PackageStream::Next::kError) return Status::kError;
    if (next == PackageStream::Next::kPackage) {
      if (p.type == static_cast<uint8_t>(PackageType::kTextMessage)) {
        if (!parse_text_message(p, &last_text_, err)) return Status::kError;
        ++text_count_;
        continue;
      }
      if (p.type != static_cast<uint8_t>(PackageType::kDataPackage)) {
        fail(err, 2, "receive", "package type %u (%s) while streaming", p.type,
             package_type_name(p.type));
        return Status::kError;
      }
      if (!parse_data_package(p, outputs_, newest, err)) return Status::kError;
      ++*packages;
      continue;
    }
    // Buffer empty: wait for more while none has arrived, then only drain what is queued.
    const Status s = fill(waiting && *packages == 0 ? ms_until(deadline) : 0, err);
    if (s == Status::kTimeout) {
      if (*packages > 0) return Status::kOk;
      if (ms_until(deadline) == 0) return Status::kTimeout;
      continue;
    }
    if (s != Status::kOk) return s;
    waiting = *packages == 0;
  }
}

RtdeClient::Status RtdeClient::send_inputs(const RecipeValues& values, RtdeError* err) {
  const size_t n = write_data_package(out_, sizeof out_, inputs_, values);
  if (n == 0) {
    fail(err, RtdeError::kNoOffset, "DATA_PACKAGE", "input recipe %u cannot be written",
         inputs_.id);
    return Status::kError;
  }
  const IoStatus s = write_all(socket_.fd(), out_, n, timeout_ms_);
  if (s == IoStatus::kOk) return Status::kOk;
  fail(err, RtdeError::kNoOffset, "connection",
       s == IoStatus::kClosed ? "closed by the controller" : "cannot send the input package");
  return s == IoStatus::kClosed ? Status::kClosed : Status::kError;
}

}  // namespace rtde
}  // namespace evade
