#include "evade/ur/ur_run.hpp"

#include <signal.h>
#include <time.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "evade/rtde/rtde_client.hpp"
#include "evade/ur/cycle_log.hpp"
#include "evade/ur/obstacle_receiver.hpp"
#include "evade/ur/rtde_hal.hpp"
#include "evade/ur/ur_contract.hpp"

namespace evade {
namespace ur {

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void on_sigint(int) {
  g_interrupted = 1;
}

uint64_t clock_ns(clockid_t id) {
  timespec t;
  clock_gettime(id, &t);
  return static_cast<uint64_t>(t.tv_sec) * 1000000000ull + static_cast<uint64_t>(t.tv_nsec);
}
uint32_t mono_us() {
  return static_cast<uint32_t>(clock_ns(CLOCK_MONOTONIC) / 1000);
}

// The state recipe: what the loop reads, in this order (indices below).
constexpr const char* kOutputs =
    "timestamp,actual_q,actual_qd,robot_mode,safety_mode,runtime_state,speed_scaling,"
    "output_int_register_24,output_int_register_25,output_int_register_26,"
    "output_int_register_27,output_int_register_28,output_int_register_29,"
    "output_double_register_24,output_double_register_25,output_double_register_26";
enum Out {
  kTimestamp,
  kActualQ,
  kActualQd,
  kRobotMode,
  kSafetyMode,
  kRuntimeState,
  kSpeedScaling,
  kProgramState,
  kSimEpisode,
  kSimStep,
  kSimPerception,
  kSimLockstep,
  kSimDone,
  kSimTarget,  // 3 registers
};
// The command recipe.
constexpr const char* kInputs =
    "input_double_register_24,input_double_register_25,input_double_register_26,"
    "input_double_register_27,input_double_register_28,input_double_register_29,"
    "input_int_register_24,input_int_register_25,input_int_register_26";
enum In { kQd0 = 0, kWatchdog = 6, kMode = 7, kStepEcho = 8 };

constexpr double kCyclePeriod = 0.01;   // [s] 100 Hz firmware cycle
constexpr uint32_t kDeadlineUs = 2000;  // command sent within one controller cycle (500 Hz)

// Cycle timing over the run (fixed-size: no allocation per cycle).
struct CycleTiming {
  uint64_t cycles = 0;
  uint64_t deadline_misses = 0;  // state-to-command latency over kDeadlineUs
  uint64_t skipped_periods = 0;  // 10 ms periods without a cycle (free-running)
  double period_sum = 0, period_sq = 0, period_max_dev = 0;  // [us] deviation from 10 ms
  uint64_t periods = 0;
  uint32_t latency_max_us = 0;
  double latency_sum_us = 0;
  uint32_t compute_max_ns = 0;
  uint64_t latency_hist[51] = {};  // 100 us bins, the last one open
  uint64_t latencies = 0;          // cycles timed (free-running only)

  void add_latency(uint32_t us) {
    ++latencies;
    latency_sum_us += us;
    if (us > latency_max_us) latency_max_us = us;
    if (us > kDeadlineUs) ++deadline_misses;
    ++latency_hist[us / 100 < 50 ? us / 100 : 50];
  }
  void add_period(double us) {
    const double dev = us - kCyclePeriod * 1e6;
    period_sum += dev;
    period_sq += dev * dev;
    if (std::fabs(dev) > period_max_dev) period_max_dev = std::fabs(dev);
    ++periods;
  }
  double latency_percentile(double p) const {
    if (latencies == 0) return 0;
    const double want = p * static_cast<double>(latencies);
    double seen = 0;
    for (int b = 0; b <= 50; ++b) {
      seen += static_cast<double>(latency_hist[b]);
      if (seen >= want) return 100.0 * (b + 1);
    }
    return 5100.0;
  }
};

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::invalid_argument("cannot read program '" + path + "'");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void upload_program(const std::string& host, uint16_t port, const std::string& text,
                    int timeout_ms) {
  rtde::Socket s;
  try {
    s = rtde::tcp_connect(host, port, timeout_ms);
  } catch (const std::runtime_error& e) {
    throw rtde::RtdeSetupError(std::string("secondary interface (program upload) ") + e.what());
  }
  const std::string line = text.back() == '\n' ? text : text + "\n";
  if (rtde::write_all(s.fd(), reinterpret_cast<const uint8_t*>(line.data()), line.size(),
                      timeout_ms) != rtde::IoStatus::kOk)
    throw rtde::RtdeSetupError("secondary interface " + host + ":" + std::to_string(port) +
                               ": cannot send the program");
}

class Run {
 public:
  explicit Run(const UrRunOptions& o)
      : o_(o), state_(std::make_unique<firmware::FirmwareState>()) {}

  int run() {
    const std::string program = read_text(o_.script_path);
    const ScriptContract contract = parse_script_contract(program, o_.script_path);
    ObstacleReceiver obstacle(o_.obstacle_address, o_.obstacle_port);
    obstacle_ = &obstacle;
    say("perception on udp %s:%u", o_.obstacle_address.c_str(), obstacle.port());

    client_.connect(o_.robot, o_.rtde_port, o_.connect_timeout_ms);
    client_.negotiate_protocol();
    const rtde::ControllerVersion v = client_.controller_version();
    say("controller %u.%u.%u.%u at %s", v.major, v.minor, v.bugfix, v.build,
        client_.endpoint().c_str());
    if (v.major < 5)
      throw rtde::RtdeSetupError("controller version " + std::to_string(v.major) + "." +
                                 std::to_string(v.minor) +
                                 ": evade-ur needs an e-Series controller (5.x, 500 Hz RTDE)");
    client_.setup_outputs(500.0, kOutputs);
    client_.setup_inputs(kInputs);
    client_.start();
    cmd_.recipe_id = client_.input_recipe().id;
    connected_ = true;
    send_mode(kModeHold);
    upload_program(o_.robot, o_.script_port, program, o_.connect_timeout_ms);
    say("program %s uploaded (watchdog %.0f Hz, speedj a=%.1f rad/s^2)", o_.script_path.c_str(),
        contract.watchdog_hz, contract.accel);
    if (!wait_for_start()) return finish(3);
    firmware::firmware_reset(o_.config, state_.get());
    if (!open_log()) return finish(2);
    std::signal(SIGINT, on_sigint);
    std::signal(SIGTERM, on_sigint);
    const int code = loop();
    return finish(code);
  }

 private:
  template <class... A>
  void say(const char* fmt, A... args) {
    if (o_.quiet) return;
    std::fprintf(stderr, "evade-ur: ");
    std::fprintf(stderr, fmt, args...);
    std::fprintf(stderr, "\n");
  }
  void say(const char* text) { say("%s", text); }

  bool send_mode(int mode, const float* qd = nullptr, int32_t step = 0) {
    for (int j = 0; j < ur5e::kNumJoints; ++j) cmd_.values[kQd0 + j].real[0] = qd ? qd[j] : 0.0;
    cmd_.values[kWatchdog].integer[0] = ++watchdog_;
    cmd_.values[kMode].integer[0] = mode;
    cmd_.values[kStepEcho].integer[0] = step;
    rtde::RtdeError err;
    if (client_.send_inputs(cmd_, &err) == rtde::RtdeClient::Status::kOk) return true;
    connected_ = false;
    reason_ = std::string("lost connection to the controller: ") + err.message;
    return false;
  }

  int64_t reg(int index) const { return state_values_.values[index].integer[0]; }

  // Waits for the program to report running (kicking the watchdog meanwhile) and for the first
  // perception packet.
  bool wait_for_start() {
    const uint64_t t0 = clock_ns(CLOCK_MONOTONIC);
    bool running = false;
    while (true) {
      const double waited = (clock_ns(CLOCK_MONOTONIC) - t0) * 1e-9;
      int n = 0;
      rtde::RtdeError err;
      const auto s = client_.receive_state(o_.state_timeout_ms, &state_values_, &n, &err);
      if (s != rtde::RtdeClient::Status::kOk) {
        reason_ = std::string("no state from the controller while starting: ") +
                  (s == rtde::RtdeClient::Status::kTimeout ? "timeout" : err.message);
        return false;
      }
      if (!obstacle_->poll(mono_us())) {
        reason_ = std::string("malformed perception packet: ") + obstacle_->error().message;
        return false;
      }
      running = reg(kProgramState) == kProgramRunning && reg(kRuntimeState) == kRuntimePlaying;
      if (running && obstacle_->has_packet()) return true;
      if (!running && waited > 3.0) {
        reason_ = "the program did not start within 3 s (runtime_state " +
                  std::to_string(reg(kRuntimeState)) + ", output_int_register_24 " +
                  std::to_string(reg(kProgramState)) +
                  "); is the robot in remote control mode (docs/ur_rtde.md)?";
        return false;
      }
      if (running && waited > o_.first_obstacle_timeout_s + 3.0) {
        reason_ = "no perception packet on udp port " + std::to_string(obstacle_->port()) +
                  " within " + std::to_string(o_.first_obstacle_timeout_s) + " s";
        return false;
      }
      if (!send_mode(kModeHold)) return false;
    }
  }

  bool open_log() {
    if (o_.log_path.empty()) return true;
    if (log_.open(o_.log_path)) return true;
    reason_ = "cannot write the cycle log '" + o_.log_path + ".tmp'";
    return false;
  }

  int loop() {
    bool have_cycle = false;
    double next_t = 0;
    uint64_t last_cycle_ns = 0;
    int64_t last_episode = -1, last_step = -1;
    uint64_t run_start = clock_ns(CLOCK_MONOTONIC);
    bool first = true;
    while (true) {
      if (g_interrupted) {
        reason_ = "Ctrl-C";
        return 0;
      }
      if (o_.max_run_s > 0 && (clock_ns(CLOCK_MONOTONIC) - run_start) * 1e-9 > o_.max_run_s) {
        reason_ = "--max-time reached";
        return 0;
      }
      // The first package is the one wait_for_start() ended on (in lockstep nothing else
      // comes until it is answered).
      int packages = 1;
      rtde::RtdeError err;
      const auto s =
          first ? rtde::RtdeClient::Status::kOk
                : client_.receive_state(o_.state_timeout_ms, &state_values_, &packages, &err);
      first = false;
      const uint32_t arrival = mono_us();
      if (s == rtde::RtdeClient::Status::kTimeout) {
        reason_ =
            "lost connection: no state package for " + std::to_string(o_.state_timeout_ms) + " ms";
        return 3;
      }
      if (s != rtde::RtdeClient::Status::kOk) {
        connected_ = s == rtde::RtdeClient::Status::kError;  // malformed: the socket still works
        reason_ = std::string(s == rtde::RtdeClient::Status::kError ? "refused state package: "
                                                                    : "lost connection: ") +
                  err.message;
        return 3;
      }
      if (!obstacle_->poll(arrival)) {
        reason_ = std::string("malformed perception packet: ") + obstacle_->error().message;
        return 3;
      }
      if (reg(kRobotMode) != kRobotModeRunning || reg(kSafetyMode) != kSafetyModeNormal) {
        reason_ = "robot stopped by its safety system (robot_mode " +
                  std::to_string(reg(kRobotMode)) + ", safety_mode " +
                  std::to_string(reg(kSafetyMode)) + "; 1 = normal, 3 = protective stop)";
        return 3;
      }
      if (reg(kRuntimeState) != kRuntimePlaying || reg(kProgramState) != kProgramRunning) {
        reason_ = "the program stopped (runtime_state " + std::to_string(reg(kRuntimeState)) +
                  ", program state " + std::to_string(reg(kProgramState)) +
                  "; the RTDE watchdog or the pendant may have stopped it)";
        return 3;
      }
      const bool lockstep = reg(kSimLockstep) == 1;
      const int64_t episode = o_.target_from_sim ? reg(kSimEpisode) : 1;
      const int64_t step = reg(kSimStep);
      if (o_.target_from_sim && reg(kSimDone) == 1) {
        reason_ = "the simulation finished its episodes";
        return 0;
      }
      const double t = state_values_.values[kTimestamp].real[0];
      bool cycle = false;
      if (episode >= 1) {
        if (lockstep) {
          cycle = episode != last_episode || step != last_step;
        } else if (!have_cycle || t >= next_t - 1e-6) {
          if (have_cycle && t >= next_t + kCyclePeriod - 1e-6)
            timing_.skipped_periods += static_cast<uint64_t>((t - next_t) / kCyclePeriod + 1e-6);
          next_t = have_cycle
                       ? next_t + kCyclePeriod * std::floor((t - next_t) / kCyclePeriod + 1 + 1e-6)
                       : t + kCyclePeriod;
          cycle = true;
          have_cycle = true;
        }
      }
      if (!cycle) {
        // No episode yet (evade-ursim between episodes): hold still, keep the watchdog fed.
        if (episode < 1 && ++idle_packages_ % 5 == 0 && !send_mode(kModeHold)) return 3;
        continue;
      }
      if (episode != last_episode) {
        firmware::firmware_reset(o_.config, state_.get());
        have_previous_obstacle_ = have_current_obstacle_ = false;
      }
      last_episode = episode;
      last_step = step;
      if (lockstep && !wait_for_perception(static_cast<uint32_t>(reg(kSimPerception)))) return 3;
      if (!cycle_once(lockstep, episode, step, t, arrival, packages)) return 3;
      const uint64_t now_ns = clock_ns(CLOCK_MONOTONIC);
      if (!lockstep && last_cycle_ns != 0) timing_.add_period((now_ns - last_cycle_ns) * 1e-3);
      last_cycle_ns = now_ns;
    }
  }

  // Lockstep: the step's perception packet is sent before its state; wait for it to be read.
  bool wait_for_perception(uint32_t sequence) {
    for (int i = 0; i < 100; ++i) {
      if (obstacle_->has_packet() &&
          static_cast<int32_t>(obstacle_->newest().sequence - sequence) >= 0)
        return true;
      rtde::wait_readable(obstacle_->fd(), 10);
      if (!obstacle_->poll(mono_us())) {
        reason_ = std::string("malformed perception packet: ") + obstacle_->error().message;
        return false;
      }
    }
    reason_ = "lockstep: perception packet " + std::to_string(sequence) + " did not arrive";
    return false;
  }

  bool cycle_once(bool lockstep, int64_t episode, int64_t step, double t, uint32_t arrival,
                  int packages) {
    const rtde::PerceptionPacket& p = obstacle_->newest();
    // The control clock: the simulated step's in lockstep (as the host SIL), the host's else.
    const uint32_t now = lockstep ? static_cast<uint32_t>(step) * 10000u : arrival;
    double age_s;
    if (lockstep) {
      // Modulo 2^64: a measurement held at step 0 was captured before the episode's clock began.
      const uint64_t age_ns = static_cast<uint64_t>(step) * 10000000ull - p.capture_time_ns;
      age_s = static_cast<int64_t>(age_ns) < 0 ? 0.0 : static_cast<double>(age_ns) * 1e-9;
    } else {
      const double capture_age =
          (static_cast<double>(clock_ns(CLOCK_REALTIME)) - static_cast<double>(p.capture_time_ns)) *
          1e-9;
      const double arrival_age = (arrival - obstacle_->arrival_us()) * 1e-6;
      age_s = std::max(0.0, std::max(capture_age, arrival_age));
      if (age_s > o_.obstacle_timeout_s) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "stale obstacle stream: the newest measurement (sequence %u) is %.0f ms old, "
                      "limit %.0f ms",
                      p.sequence, age_s * 1e3, o_.obstacle_timeout_s * 1e3);
        reason_ = buf;
        return false;
      }
    }
    double centre[3] = {p.centre[0], p.centre[1], p.centre[2]};
    uint32_t obstacle_stamp = now - static_cast<uint32_t>(age_s * 1e6 + 0.5);
    // Latency compensation: move the measurement forward over its age with the velocity of the
    // last two measurements, and stamp it now.
    if (!have_current_obstacle_ || p.sequence != current_obstacle_.sequence) {
      previous_obstacle_ = current_obstacle_;
      have_previous_obstacle_ = have_current_obstacle_;
      current_obstacle_ = p;
      have_current_obstacle_ = true;
    }
    if (o_.latency_comp && have_previous_obstacle_ &&
        p.capture_time_ns > previous_obstacle_.capture_time_ns) {
      const double dt =
          static_cast<double>(p.capture_time_ns - previous_obstacle_.capture_time_ns) * 1e-9;
      for (int a = 0; a < 3; ++a)
        centre[a] += (p.centre[a] - previous_obstacle_.centre[a]) / dt * age_s;
      obstacle_stamp = now;
    }
    double target[3];
    for (int a = 0; a < 3; ++a)
      target[a] = o_.target_from_sim ? state_values_.values[kSimTarget + a].real[0] : o_.target[a];
    hal_.set_clock(now);
    hal_.set_joints(state_values_.values[kActualQ].real, lockstep ? now : arrival);
    hal_.set_target(target);
    hal_.set_obstacle(centre, p.radius, obstacle_stamp);
    const firmware::CycleOutput& out = firmware::firmware_cycle(o_.config, state_.get(), hal_);
    if (!send_mode(kModeRun, hal_.command(), static_cast<int32_t>(step))) return false;
    const uint32_t latency = mono_us() - arrival;
    ++timing_.cycles;
    if (!lockstep) timing_.add_latency(latency);
    if (state_->stats.last_ticks > timing_.compute_max_ns)
      timing_.compute_max_ns = state_->stats.last_ticks;
    if (log_.is_open()) log_row(out, episode, step, t, age_s, p.sequence, packages, latency);
    return true;
  }

  void log_row(const firmware::CycleOutput& out, int64_t episode, int64_t step, double t,
               double age_s, uint32_t seq, int packages, uint32_t latency) {
    CycleRecord r;
    r.step = step;
    r.episode = episode;
    r.controller_time = t;
    for (int j = 0; j < ur5e::kNumJoints; ++j) {
      r.q[j] = hal_.joints().q[j];
      r.qdot[j] = out.qdot[j];
    }
    for (int a = 0; a < 3; ++a) r.obstacle[a] = hal_.obstacle().centre[a];
    hal_.read_target(r.target);
    r.clearance = out.clearance;
    r.source = static_cast<int>(out.source);
    r.reason = static_cast<int>(out.reason);
    r.obstacle_age_ms = age_s * 1e3;
    r.obstacle_seq = seq;
    r.packages = packages;
    r.latency_us = latency;
    r.compute_us = state_->stats.last_ticks / 1000u;
    log_.push(r);
  }

  // The controlled stop: mode 2 (the program's stopj) until it reports stopped or the arm is
  // still, then pause the stream.
  void controlled_stop() {
    if (!connected_) return;
    const float zero[ur5e::kNumJoints] = {};
    const uint64_t t0 = clock_ns(CLOCK_MONOTONIC);
    while ((clock_ns(CLOCK_MONOTONIC) - t0) * 1e-9 < 1.0) {
      if (!send_mode(kModeStop, zero)) return;
      int n = 0;
      rtde::RtdeError err;
      if (client_.receive_state(o_.state_timeout_ms, &state_values_, &n, &err) !=
          rtde::RtdeClient::Status::kOk)
        return;
      double speed = 0;
      for (int j = 0; j < ur5e::kNumJoints; ++j)
        speed = std::max(speed, std::fabs(state_values_.values[kActualQd].real[j]));
      if (reg(kProgramState) == kProgramStopped || reg(kRuntimeState) != kRuntimePlaying ||
          speed < 1e-3) {
        stopped_cleanly_ = true;
        break;
      }
    }
    try {
      client_.pause();
    } catch (const rtde::RtdeSetupError&) {
    }
  }

  int finish(int code) {
    if (code != 2) controlled_stop();
    client_.close();
    log_.close();
    if (log_.dropped() > 0)
      std::fprintf(stderr, "evade-ur: the cycle log dropped %llu rows (its writer fell behind)\n",
                   static_cast<unsigned long long>(log_.dropped()));
    const double n = static_cast<double>(timing_.periods);
    const double mean = n > 0 ? timing_.period_sum / n : 0;
    const double sd = n > 1 ? std::sqrt(std::max(0.0, timing_.period_sq / n - mean * mean)) : 0;
    if (timing_.cycles > 0)
      say("%llu cycles; period jitter (vs 10 ms) mean %.1f us, sd %.1f us, max %.1f us; "
          "state-to-command latency mean %.0f us, p99 <= %.0f us, max %u us; deadline (2 ms) "
          "misses %llu; skipped periods %llu; compute max %u us",
          static_cast<unsigned long long>(timing_.cycles), mean, sd, timing_.period_max_dev,
          timing_.latencies ? timing_.latency_sum_us / static_cast<double>(timing_.latencies) : 0.0,
          timing_.latency_percentile(0.99), timing_.latency_max_us,
          static_cast<unsigned long long>(timing_.deadline_misses),
          static_cast<unsigned long long>(timing_.skipped_periods), timing_.compute_max_ns / 1000);
    if (!o_.stats_json.empty()) {
      const std::string tmp = o_.stats_json + ".tmp";
      if (FILE* f = std::fopen(tmp.c_str(), "w")) {
        std::fprintf(
            f,
            "{\"cycles\": %llu, \"periods\": %llu, \"period_dev_mean_us\": %.3f, "
            "\"period_dev_sd_us\": %.3f, \"period_dev_max_us\": %.3f, "
            "\"latency_mean_us\": %.3f, \"latency_p99_us\": %.0f, \"latency_max_us\": %u, "
            "\"deadline_us\": %u, \"deadline_misses\": %llu, \"skipped_periods\": %llu, "
            "\"compute_max_us\": %u, \"exit_code\": %d, \"stop_reason\": \"%s\", "
            "\"stopped_cleanly\": %s, \"perception_packets\": %llu}\n",
            static_cast<unsigned long long>(timing_.cycles),
            static_cast<unsigned long long>(timing_.periods), mean, sd, timing_.period_max_dev,
            timing_.latencies ? timing_.latency_sum_us / static_cast<double>(timing_.latencies)
                              : 0.0,
            timing_.latency_percentile(0.99), timing_.latency_max_us, kDeadlineUs,
            static_cast<unsigned long long>(timing_.deadline_misses),
            static_cast<unsigned long long>(timing_.skipped_periods), timing_.compute_max_ns / 1000,
            code, json_escape(reason_).c_str(), stopped_cleanly_ ? "true" : "false",
            static_cast<unsigned long long>(obstacle_ ? obstacle_->packets() : 0));
        std::fclose(f);
        std::rename(tmp.c_str(), o_.stats_json.c_str());
      }
    }
    if (code == 0)
      say("stopped: %s%s", reason_.c_str(), stopped_cleanly_ ? " (controlled stop done)" : "");
    else
      std::fprintf(stderr, "evade-ur: %s: %s%s\n", code == 2 ? "error" : "stopped", reason_.c_str(),
                   connected_ ? (stopped_cleanly_ ? " (controlled stop done)" : "")
                              : " (no connection: the program's RTDE watchdog stops the arm)");
    obstacle_ = nullptr;
    return code;
  }

  static std::string json_escape(const std::string& s) {
    std::string out;
    for (char c : s) {
      if (c == '"' || c == '\\') out += '\\';
      out += (static_cast<unsigned char>(c) < 0x20) ? ' ' : c;
    }
    return out;
  }

  const UrRunOptions& o_;
  std::unique_ptr<firmware::FirmwareState> state_;  // ~4 KB, allocated once at set-up
  rtde::RtdeClient client_;
  RtdeHal hal_;
  ObstacleReceiver* obstacle_ = nullptr;
  rtde::RecipeValues state_values_, cmd_;
  int32_t watchdog_ = 0;
  uint64_t idle_packages_ = 0;
  bool connected_ = false, stopped_cleanly_ = false;
  bool have_previous_obstacle_ = false, have_current_obstacle_ = false;
  rtde::PerceptionPacket previous_obstacle_, current_obstacle_;
  CycleTiming timing_;
  CycleLog log_;  // ~1 MB ring: the Run object lives on the heap (run_ur)
  std::string reason_ = "finished";
};

}  // namespace

int run_ur(const UrRunOptions& options) {
  auto run = std::make_unique<Run>(options);
  try {
    return run->run();
  } catch (const rtde::RtdeSetupError& e) {
    std::fprintf(stderr, "evade-ur: error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "evade-ur: error: %s\n", e.what());
    return 2;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "evade-ur: error: %s\n", e.what());
    return 2;
  }
}

}  // namespace ur
}  // namespace evade
