// The safety filter in the training loop (TrainConfig::safety_filter): one filter state per
// environment, run between the actor's actions and VecEnv::step exactly as `policy+filter:` runs
// it in evaluation (the nominal command = action x kActionScale, in float; the filter's command
// back to an action). The replay buffer keeps the actor's action, so the filter is part of the
// environment the agent learns. Its states are part of a full checkpoint (a resumed run is
// bit-identical to an uninterrupted one).
#pragma once

#include <string>
#include <vector>

#include "common/binary_io.hpp"
#include "evade/runtime/safety_filter.hpp"
#include "sac/mlp.hpp"
#include "sim/vec_env.hpp"

namespace evade::sac {

class TrainingFilter {
 public:
  // Reads the parameter file (throws std::runtime_error naming config key, file and key).
  TrainingFilter(const std::string& params_file, int num_envs);

  // actions: kActionDim x num_envs, the actor's; writes the filtered ones to *executed (same
  // shape), from each environment's current inputs.
  void apply(const VecEnv& venv, const Mat<float>& actions, Mat<float>* executed);
  // The mean over the joints of (executed - action)^2 of environment i's last apply().
  static double change(const Mat<float>& actions, const Mat<float>& executed, int i);
  // An episode of environment i ended: its filter starts afresh with the next one.
  void reset(int i);

  // Cycles run and cycles where the filter changed the action, since the start of the run.
  long long cycles() const { return cycles_; }
  long long acted() const { return acted_; }

  void save(BinaryWriter* w) const;
  void load(BinaryReader* r);

 private:
  SafetyFilterConfig config_;
  std::vector<SafetyFilterState> states_;
  long long cycles_ = 0, acted_ = 0;
};

}  // namespace evade::sac
