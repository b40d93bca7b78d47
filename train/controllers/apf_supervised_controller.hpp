// The supervisor (runtime/supervisor.hpp) around a primary controller with the APF fallback,
// for `evade eval`:
//   policy+apf:MODEL.safetensors,PARAMS.json[,clearance=M][,hold=N][,arithmetic=strict|fma]
//   supervised:KIND[:ARG],PARAMS.json[,clearance=M][,hold=N]   (any primary, e.g. "scripted")
// policy+apf:M,P is supervised:policy:M,P. clearance=M enables rule 7 (APF below M metres of
// robot-obstacle clearance), hold=N its hysteresis in cycles; arithmetic= is the policy's
// (policy:M,arithmetic=..., the bits of the firmware built in that arithmetic). In the simulator
// the inputs are fresh every cycle (stamps = the cycle's time), so the watchdog fires only under
// injected faults (evade eval --faults, eval/fault_injection.hpp); the other rules see exactly what
// the robot would.
#pragma once

#include <atomic>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "controllers/controller.hpp"
#include "evade/runtime/obstacle_stamp.hpp"
#include "evade/runtime/supervisor.hpp"

namespace evade {

// How often each source, reason and flag occurred, summed over every controller of a factory
// (each worker thread's controller adds its cycles).
struct SupervisorUsage {
  std::atomic<long long> cycles{0};
  std::atomic<long long> source[kNumSupervisorSources] = {};
  std::atomic<long long> reason[kNumSupervisorReasons] = {};
  std::atomic<long long> flag[kNumSupervisorFlags] = {};

  void add(const SupervisorOutput& out);
  // {"cycles": N, "source": {"policy": {"cycles": n, "percent": p}, ...}, "reason": {...},
  //  "flags": {...}} (reasons and flags that never occurred are left out).
  nlohmann::json to_json() const;
  // "supervisor: policy 97.1 %, apf 2.9 %, stop 0.0 % of N cycles; reasons: ..."
  std::string format() const;
};

class ApfSupervisedController : public Controller {
 public:
  ApfSupervisedController(std::unique_ptr<Controller> primary, const SupervisorConfig& config,
                          std::shared_ptr<SupervisorUsage> usage);
  void reset() override;
  void step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) override;
  bool attach_faults(FaultInjector* faults) override;
  void begin_episode(const EpisodeSpec& episode) override { primary_->begin_episode(episode); }
  const SupervisorOutput& last_output() const { return last_; }

 private:
  std::unique_ptr<Controller> primary_;
  SupervisorConfig config_;
  SupervisorState state_;
  std::shared_ptr<SupervisorUsage> usage_;
  SupervisorOutput last_ = {};
  uint32_t cycle_ = 0;
  ObstacleStamper obstacle_stamper_;  // the obstacle's capture stamp, as the SIL HAL's
  FaultInjector* faults_ = nullptr;
};

struct SupervisedSpec {
  std::string primary;  // controller spec of the primary, e.g. "policy:models/policy.safetensors"
  std::string apf_params;       // APF parameter file
  float apf_clearance = -1.0f;  // rule 7 off
  int apf_hold_cycles = 10;
  double obstacle_age = -1.0;  // [s] supervisor's obstacle watchdog; < 0: SupervisorConfig's
  std::string arithmetic;      // policy+apf only: the policy's arithmetic=strict|fma ("": strict)
};

// Parses the two syntaxes above. Returns false if `spec` is neither kind; throws
// std::invalid_argument naming the part for a malformed one.
bool parse_supervised_spec(const std::string& spec, SupervisedSpec* out);

// Factory of supervised controllers; every controller adds its cycles to *usage (if non-null).
// Throws std::invalid_argument for a bad primary or parameter file.
ControllerFactory make_supervised_factory(const SupervisedSpec& spec,
                                          std::shared_ptr<SupervisorUsage> usage);

}  // namespace evade
