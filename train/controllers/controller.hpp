// Controller: what every controller the evaluator can run implements (scripted, zero, policy,
// APF, policy under the supervisor). Raw, noisy inputs in; joint velocity command out.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "evade/runtime/observation.hpp"

namespace evade {

class FaultInjector;  // eval/fault_injection.hpp
struct EpisodeSpec;   // sim/task_sampler.hpp

class Controller {
 public:
  virtual ~Controller() = default;
  // Start of an episode: forget all internal state.
  virtual void reset() = 0;
  // Privileged hook, called by the evaluator after reset(): the episode itself (true obstacle
  // path and perturbation). Only the oracle (a yardstick, oracle_controller.hpp) reads it; every
  // product controller ignores it and sees nothing but RawInputs.
  virtual void begin_episode(const EpisodeSpec& /*episode*/) {}
  // One 100 Hz cycle. qdot_cmd [rad/s]; the environment limits it to +-pi.
  virtual void step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) = 0;
  // Fault injection (evade eval --faults): a controller that supervises another takes the
  // injector, applies its command faults between the two and reads its stamps, and returns
  // true. Otherwise (false) the evaluator applies the command faults to this controller's
  // output on its way to the robot.
  virtual bool attach_faults(FaultInjector* /*faults*/) { return false; }
};

// Makes one fresh controller per episode worker (controllers are not shared across threads).
using ControllerFactory = std::function<std::unique_ptr<Controller>()>;

// Parses "KIND[:ARG]" (e.g. "scripted", "zero") into a factory; throws std::invalid_argument
// naming the kind or argument on bad input.
ControllerFactory make_controller_factory(const std::string& spec);

}  // namespace evade
