// SimController: evade-ursim's simulated UR controller. The benchmark environment (ReachEnv, the
// episode generator of `evade eval`) behind an RTDE server, a secondary-interface listener that
// runs the evade program (firmware/ur/evade_control.script, interpreted by its contract), and
// the perception system sending each obstacle measurement of the episode's perception profile
// (benchmark v2 item 4: ideal every step, a camera slower, late and lossy) as a UDP packet.
//
// Free-running: a 500 Hz controller cycle on the wall clock; every 5th cycle the environment
// takes one 10 ms control step with the command registers (zero while the program holds,
// stopped or absent), so the state changes at 100 Hz and streams at 500 Hz. Lockstep: the
// environment takes one step per command package that echoes the step's number, so a client
// that answers each state computes exactly what the host SIL computes.
//
// The program's contract: speedj on input_double_register_24..29 (mode 1) within the
// benchmark's speed and acceleration limits (the environment's limiter), hold (mode 0), stopj
// (mode 2: the program ends), and the RTDE watchdog: no update of input_int_register_24 for
// 1 / EVADE_WATCHDOG_HZ s stops the program.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "evade/rtde/rtde_server.hpp"
#include "evade/rtde/socket.hpp"
#include "evade/ur/ur_contract.hpp"
#include "eval/evaluator.hpp"
#include "sim/reach_env.hpp"
#include "ursim/script_listener.hpp"

namespace evade {
namespace ursim {

struct SimOptions {
  Dataset dataset = Dataset::kCombined;
  uint64_t seed = spec::kEvalSeedBase;
  int episodes = 1;
  PerceptionSpec perception;  // how the perception system measures the obstacle (default ideal)
  bool lockstep = false;
  std::string listen = "127.0.0.1";
  uint16_t rtde_port = 30004;
  uint16_t script_port = 30002;
  std::string perception_host = "127.0.0.1";
  uint16_t perception_port = 30010;
  double max_wall_s = 0;            // 0: no limit
  bool exit_on_disconnect = false;  // end when the last RTDE client has gone (tests)
  // > 0: a protective stop this many seconds (wall) after the program started (tests): the
  // safety system halts the program and reports safety_mode 3 from then on.
  double protective_stop_after_s = 0;
  bool quiet = false;
};

// How the program ended, for the connection-loss tests.
struct ProgramStop {
  std::string reason;             // "watchdog", "stopj", "replaced", "episodes done"
  double wall_since_input = 0;    // [s] last input update -> stop
  double sim_to_standstill = -1;  // [s] simulated time from the stop to all |qdot| < 1e-3
  int episode = 0;                // 1-based episode it happened in, 0: between episodes
};

struct TimingStats {
  uint64_t ticks = 0;
  uint64_t late_ticks = 0;  // woke more than 1 ms after the tick's time
  double max_late_s = 0;
  // [s] the longest of each piece of a free-running tick (where a late tick comes from)
  double max_serve_s = 0, max_start_episode_s = 0, max_step_s = 0, max_publish_s = 0;
};

class SimController {
 public:
  SimController(const SimOptions& options, std::shared_ptr<const SimModel> model);
  uint16_t rtde_port() const { return server_.port(); }
  uint16_t script_port() const { return script_.port(); }
  // Runs until every episode is done (and the client has seen it) or max_wall_s.
  void run();

  const std::vector<EpisodeResult>& results() const { return results_; }
  const std::vector<ProgramStop>& stops() const { return stops_; }
  const TimingStats& timing() const { return timing_; }
  int refused_programs() const { return refused_programs_; }
  double wall_time_s() const { return wall_time_s_; }

 private:
  void register_variables();
  void serve(double wall);
  void load_program(const std::string& text, double wall);
  void stop_program(const char* reason, double wall);
  void start_episode();
  void step_episode(const double qdot[ur5e::kNumJoints]);
  void command(double qdot[ur5e::kNumJoints]) const;
  void publish_state();
  void send_perception();
  int mode() const;
  void say(const std::string& text) const;

  SimOptions o_;
  std::shared_ptr<const SimModel> model_;
  rtde::RtdeServer server_;
  ScriptListener script_;
  rtde::Socket perception_;
  ReachEnv env_;
  // Variables (indices into the server's table).
  int v_timestamp_, v_q_, v_qd_, v_target_qd_, v_robot_mode_, v_safety_mode_, v_runtime_,
      v_speed_scaling_;
  int v_out_int_[48], v_out_double_[48], v_in_int_[48], v_in_double_[48];
  // The program.
  bool running_ = false;
  ur::ScriptContract contract_;
  uint64_t watchdog_updates_ = 0;
  double last_input_wall_ = 0;
  double program_start_wall_ = 0;
  bool protective_stop_ = false;
  int refused_programs_ = 0;
  // Episodes.
  bool active_ = false;
  int next_episode_ = 0;  // 0-based index of the next episode to start
  int step_ = 0;
  double sim_time_ = 0;            // controller timestamp [s]
  uint64_t consumed_updates_ = 0;  // lockstep: the watchdog update count of the last command used
  uint32_t perception_seq_ = 0;
  int pending_standstill_ = -1;  // index into stops_ awaiting standstill
  double stop_sim_time_ = 0;
  std::vector<EpisodeResult> results_;
  std::vector<ProgramStop> stops_;
  TimingStats timing_;
  double wall_time_s_ = 0;
  bool had_client_ = false;
};

}  // namespace ursim
}  // namespace evade
