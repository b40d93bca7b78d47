#include "ursim/sim_controller.hpp"

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "evade/rtde/perception_packet.hpp"
#include "evade/runtime/obstacle_stamp.hpp"
#include "sim/task_sampler.hpp"

namespace evade {
namespace ursim {

namespace {

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

uint64_t realtime_ns() {
  timespec t;
  clock_gettime(CLOCK_REALTIME, &t);
  return static_cast<uint64_t>(t.tv_sec) * 1000000000ull + static_cast<uint64_t>(t.tv_nsec);
}

constexpr double kTick = 0.002;  // [s] the e-Series controller cycle
constexpr int kTicksPerStep = 5;
constexpr double kDoneLinger = 0.3;  // [s] the done flag streams this long before the end
// Four standard deviations of the benchmark's action noise (0.02 of pi rad/s, on every joint
// even under a zero command): below it the arm counts as standing still.
constexpr double kStandstillSpeed = 4 * spec::kActionNoise * spec::kActionScale;

EnvOptions env_options(const SimOptions& o) {
  EnvOptions e;
  e.perception = o.perception;
  return e;
}

}  // namespace

SimController::SimController(const SimOptions& options, std::shared_ptr<const SimModel> model)
    : o_(options),
      model_(model),
      server_(rtde::RtdeServer::Options{options.listen, options.rtde_port, 500.0, {5, 11, 0, 0}}),
      script_(options.listen, options.script_port),
      perception_(rtde::udp_connect(options.perception_host, options.perception_port)),
      env_(model, env_options(options)) {
  register_variables();
  publish_state();
}

void SimController::register_variables() {
  using rtde::FieldType;
  v_timestamp_ = server_.add_output("timestamp", FieldType::kDouble);
  v_q_ = server_.add_output("actual_q", FieldType::kVector6d);
  v_qd_ = server_.add_output("actual_qd", FieldType::kVector6d);
  v_target_qd_ = server_.add_output("target_qd", FieldType::kVector6d);
  v_robot_mode_ = server_.add_output("robot_mode", FieldType::kInt32);
  v_safety_mode_ = server_.add_output("safety_mode", FieldType::kInt32);
  v_runtime_ = server_.add_output("runtime_state", FieldType::kUint32);
  v_speed_scaling_ = server_.add_output("speed_scaling", FieldType::kDouble);
  char name[64];
  for (int i = 0; i < 48; ++i) {
    std::snprintf(name, sizeof name, "output_int_register_%d", i);
    v_out_int_[i] = server_.add_output(name, FieldType::kInt32);
    std::snprintf(name, sizeof name, "output_double_register_%d", i);
    v_out_double_[i] = server_.add_output(name, FieldType::kDouble);
    std::snprintf(name, sizeof name, "input_int_register_%d", i);
    v_in_int_[i] = server_.add_input(name, FieldType::kInt32);
    std::snprintf(name, sizeof name, "input_double_register_%d", i);
    v_in_double_[i] = server_.add_input(name, FieldType::kDouble);
  }
}

void SimController::say(const std::string& text) const {
  if (!o_.quiet) std::fprintf(stderr, "evade-ursim: %s\n", text.c_str());
}

int SimController::mode() const {
  return static_cast<int>(server_.input(v_in_int_[25]).integer[0]);
}

void SimController::load_program(const std::string& text, double wall) {
  ur::ScriptContract c;
  try {
    c = ur::parse_script_contract(text, "secondary interface");
  } catch (const std::invalid_argument& e) {
    ++refused_programs_;
    say(std::string("refused program: ") + e.what());
    return;
  }
  // The environment's limiter is the benchmark's: a program asking for other limits would be
  // simulated wrongly, so it is refused rather than run.
  auto differs = [](double a, double b) { return std::fabs(a - b) > 1e-6 * std::fabs(b); };
  std::string bad;
  if (differs(c.speed_limit, spec::kMaxJointSpeed)) bad = "EVADE_SPEED_LIMIT";
  if (differs(c.accel, spec::kMaxJointAccel)) bad = "EVADE_ACCEL";
  if (differs(c.stop_decel, spec::kMaxJointAccel)) bad = "EVADE_STOP_DECEL";
  if (!bad.empty()) {
    ++refused_programs_;
    say("refused program: " + bad + " differs from the simulated limiter (speed " +
        std::to_string(spec::kMaxJointSpeed) + " rad/s, acceleration " +
        std::to_string(spec::kMaxJointAccel) + " rad/s^2)");
    return;
  }
  if (protective_stop_) {  // a real controller needs the pendant to clear it first
    ++refused_programs_;
    say("refused program: the robot is in a protective stop");
    return;
  }
  if (running_) stop_program("replaced", wall);
  contract_ = c;
  running_ = true;
  watchdog_updates_ = server_.input_updates(v_in_int_[24]);
  consumed_updates_ = watchdog_updates_;
  last_input_wall_ = wall;
  program_start_wall_ = wall;
  say("program running (watchdog " + std::to_string(c.watchdog_hz) + " Hz)");
}

void SimController::stop_program(const char* reason, double wall) {
  running_ = false;
  ProgramStop s;
  s.reason = reason;
  s.wall_since_input = wall - last_input_wall_;
  s.episode = active_ ? next_episode_ : 0;
  stop_sim_time_ = sim_time_;
  if (!active_) s.sim_to_standstill = 0;
  stops_.push_back(s);
  pending_standstill_ = active_ ? static_cast<int>(stops_.size()) - 1 : -1;
  char buf[160];
  std::snprintf(buf, sizeof buf, "program stopped: %s (%.3f s after the last input)", reason,
                s.wall_since_input);
  say(buf);
}

void SimController::serve(double wall) {
  std::string program, refusal;
  if (script_.poll(&program, &refusal)) {
    if (program.empty()) {
      ++refused_programs_;
      say("refused program: " + refusal);
    } else {
      load_program(program, wall);
    }
  }
  if (!running_) return;
  if (o_.protective_stop_after_s > 0 && wall - program_start_wall_ > o_.protective_stop_after_s) {
    protective_stop_ = true;
    stop_program("protective stop", wall);
    return;
  }
  const uint64_t updates = server_.input_updates(v_in_int_[24]);
  if (updates != watchdog_updates_) {
    watchdog_updates_ = updates;
    last_input_wall_ = wall;
  }
  if (wall - last_input_wall_ > 1.0 / contract_.watchdog_hz) {
    stop_program("watchdog", wall);
    return;
  }
  if (mode() == ur::kModeStop) stop_program("stopj", wall);
}

void SimController::start_episode() {
  Rng rng = episode_rng(o_.seed, static_cast<uint64_t>(next_episode_));
  env_.reset(sample_episode(o_.dataset, rng));
  active_ = true;
  step_ = 0;
  ++next_episode_;
}

void SimController::command(double qdot[ur5e::kNumJoints]) const {
  const bool run = running_ && mode() == ur::kModeRun;
  for (int j = 0; j < ur5e::kNumJoints; ++j)
    qdot[j] = run ? server_.input(v_in_double_[ur::kCommandRegister + j]).real[0] : 0.0;
}

void SimController::step_episode(const double qdot[ur5e::kNumJoints]) {
  env_.step_velocity(qdot);
  ++step_;
  if (o_.lockstep) sim_time_ += spec::kControlDt;
  if (pending_standstill_ >= 0) {
    double v[ur5e::kNumJoints];
    env_.sim().joint_velocities(v);
    double m = 0;
    for (double x : v) m = std::max(m, std::fabs(x));
    if (m < kStandstillSpeed) {
      stops_[pending_standstill_].sim_to_standstill =
          sim_time_ + (o_.lockstep ? 0.0 : kTick) - stop_sim_time_;
      pending_standstill_ = -1;
    }
  }
  if (env_.outcome() == Outcome::kRunning) return;
  EpisodeResult r;
  r.seed = o_.seed;
  r.index = next_episode_ - 1;
  r.type = env_.episode().motion.type;
  r.outcome = env_.outcome();
  r.steps = env_.steps();
  r.min_clearance = env_.min_clearance();
  r.episode_return = env_.episode_return();
  r.has_contact = env_.contact() != nullptr;
  r.contact = r.has_contact ? *env_.contact() : ContactReport{};
  results_.push_back(r);
  active_ = false;
  pending_standstill_ = -1;
  say("episode " + std::to_string(r.index) + ": " + outcome_name(r.outcome) + " after " +
      std::to_string(r.steps) + " steps");
}

void SimController::send_perception() {
  const RawInputs& in = env_.inputs();
  // A measurement is sent when it arrives (every step under ideal perception; slower, late or
  // lost under a camera profile), and the one held at an episode's first step.
  if (step_ > 0 && in.obstacle_new == 0) return;
  rtde::PerceptionPacket p;
  p.sequence = ++perception_seq_;
  // Captured obstacle_age before this observation, rounded to the microsecond as the host SIL's
  // HAL stamps it (obstacle_stamp.hpp), on the episode's simulated clock in lockstep (may wrap
  // below zero at the first step; evade-ur subtracts modulo 2^64) or the wall clock.
  const uint32_t now_us = static_cast<uint32_t>(step_) * 10000u;
  const uint32_t age_us = now_us - obstacle_capture_stamp_us(now_us, in.obstacle_age);
  const uint64_t now_ns = o_.lockstep ? static_cast<uint64_t>(step_) * 10000000ull : realtime_ns();
  p.capture_time_ns = now_ns - static_cast<uint64_t>(age_us) * 1000ull;
  for (int a = 0; a < 3; ++a) p.centre[a] = in.obstacle_centre[a];
  p.radius = in.obstacle_radius;
  uint8_t buf[rtde::kPerceptionPacketBytes];
  rtde::write_perception_packet(buf, sizeof buf, p);
  rtde::send_datagram(perception_.fd(), buf, sizeof buf);  // UDP: a lost packet stays lost
}

void SimController::publish_state() {
  const RawInputs& in = env_.inputs();
  server_.output(v_timestamp_).real[0] = sim_time_;
  double qd[ur5e::kNumJoints];
  env_.sim().joint_velocities(qd);
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    server_.output(v_q_).real[j] = in.q[j];  // the benchmark's measured (noisy) joint angles
    server_.output(v_qd_).real[j] = qd[j];
    server_.output(v_target_qd_).real[j] = env_.sim().command()[j];
  }
  server_.output(v_robot_mode_).integer[0] = ur::kRobotModeRunning;
  server_.output(v_safety_mode_).integer[0] = protective_stop_ ? 3 : ur::kSafetyModeNormal;
  server_.output(v_runtime_).integer[0] = running_ ? ur::kRuntimePlaying : 1;
  server_.output(v_speed_scaling_).real[0] = 1.0;
  const bool done = next_episode_ >= o_.episodes && !active_;
  server_.output(v_out_int_[24]).integer[0] =
      running_ ? ur::kProgramRunning : (stops_.empty() ? ur::kProgramNone : ur::kProgramStopped);
  server_.output(v_out_int_[25]).integer[0] = active_ ? next_episode_ : 0;
  server_.output(v_out_int_[26]).integer[0] = step_;
  server_.output(v_out_int_[27]).integer[0] = static_cast<int32_t>(perception_seq_);
  server_.output(v_out_int_[28]).integer[0] = o_.lockstep ? 1 : 0;
  server_.output(v_out_int_[29]).integer[0] = done ? 1 : 0;
  for (int a = 0; a < 3; ++a)
    server_.output(v_out_double_[ur::kSimTargetRegister + a]).real[0] = in.target[a];
}

void SimController::run() {
  const double start = wall_now();
  double done_since = -1;
  uint64_t tick = 0;
  double last_idle = 0;  // lockstep: the last idle publication [s, wall]
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (true) {
    const double wall = wall_now();
    if (o_.max_wall_s > 0 && wall - start > o_.max_wall_s) {
      say("--max-wall reached");
      break;
    }
    if (o_.exit_on_disconnect) {
      if (server_.clients() > 0) had_client_ = true;
      if (had_client_ && server_.clients() == 0) {
        say("the last RTDE client disconnected");
        break;
      }
    }
    const bool done = next_episode_ >= o_.episodes && !active_;
    if (done) {
      if (done_since < 0) done_since = wall;
      if (wall - done_since > kDoneLinger) {
        if (running_) stop_program("episodes done", wall);
        break;
      }
    }
    if (o_.lockstep) {
      server_.poll(1);
      serve(wall);
      if (running_ && !active_ && next_episode_ < o_.episodes) {
        start_episode();
        send_perception();
        publish_state();
        server_.publish_all();
        continue;
      }
      if (active_ && running_) {
        // One step per command package that answers this step.
        if (server_.input_updates(v_in_int_[24]) > consumed_updates_ &&
            server_.input(v_in_int_[26]).integer[0] == step_ && mode() == ur::kModeRun) {
          consumed_updates_ = server_.input_updates(v_in_int_[24]);
          double qdot[ur5e::kNumJoints];
          command(qdot);
          step_episode(qdot);
          if (active_) {
            send_perception();
            publish_state();
            server_.publish_all();
          }
        }
        if (active_) continue;
      }
      if (active_ && !running_) {  // the program stopped: the arm brakes, the episode runs out
        const double zero[ur5e::kNumJoints] = {};
        step_episode(zero);
        continue;
      }
      // Idle (no program, or between the last episode and the end): stream at 500 Hz.
      if (wall - last_idle >= kTick) {
        last_idle = wall;
        sim_time_ += kTick;
        publish_state();
        server_.publish(tick++);
      }
      continue;
    }
    // Free-running: one 500 Hz controller cycle per tick of the monotonic clock.
    next.tv_nsec += static_cast<long>(kTick * 1e9);
    if (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    timespec woke;
    clock_gettime(CLOCK_MONOTONIC, &woke);
    const double late = (woke.tv_sec - next.tv_sec) + (woke.tv_nsec - next.tv_nsec) * 1e-9;
    ++timing_.ticks;
    if (late > 1e-3) ++timing_.late_ticks;
    timing_.max_late_s = std::max(timing_.max_late_s, late);
    double t = wall_now();
    auto lap = [&t](double* max) {
      const double now = wall_now();
      *max = std::max(*max, now - t);
      t = now;
    };
    server_.poll(0);
    serve(t);
    lap(&timing_.max_serve_s);
    if (running_ && !active_ && next_episode_ < o_.episodes) {
      start_episode();
      send_perception();
      lap(&timing_.max_start_episode_s);
    }
    if (tick % kTicksPerStep == 0 && active_) {
      double qdot[ur5e::kNumJoints];
      command(qdot);
      step_episode(qdot);
      if (active_) send_perception();
      lap(&timing_.max_step_s);
    }
    sim_time_ += kTick;
    publish_state();
    server_.publish(tick++);
    lap(&timing_.max_publish_s);
  }
  wall_time_s_ = wall_now() - start;
}

}  // namespace ursim
}  // namespace evade
