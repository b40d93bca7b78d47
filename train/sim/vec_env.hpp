// VecEnv: N independent ReachEnvs stepped together on a thread pool (the paper's 10 parallel
// environments). Each environment draws its episodes from its own stream, episode k of
// environment i being episode_rng(seed, i << 32 | k), and finished environments reset at once,
// so the whole run is a function of (seed, N) only, whatever the thread count.
// Observations come from the runtime's observation builder, exactly as on the robot.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/thread_pool.hpp"
#include "evade/runtime/observation.hpp"
#include "sim/reach_env.hpp"

namespace evade {

struct VecEnvOptions {
  int num_envs = 10;
  uint64_t seed = 1;
  Dataset dataset = Dataset::kCombined;
  ObsLayout layout = ObsLayout::kPaper;
  EnvOptions env;
};

// What ended in the last step, per environment (valid where done is set).
struct EpisodeEnd {
  Outcome outcome;
  int steps;
  double episode_return;
};

class VecEnv {
 public:
  VecEnv(std::shared_ptr<const SimModel> model, VecEnvOptions options, ThreadPool* pool);

  int size() const { return options_.num_envs; }
  int obs_dim() const { return obs_dim_; }
  // Current observations, row-major [size()][obs_dim()].
  const float* observations() const { return obs_.data(); }
  // Steps every environment with actions [size()][6] in [-1, 1] (clipped here). Environments
  // whose episode ended are reset; their last observation is kept in final_observations().
  void step(const float* actions);

  const float* rewards() const { return rewards_.data(); }
  const uint8_t* dones() const { return dones_.data(); }
  // 1 where the episode ended by the time limit (bootstrapping continues), 0 otherwise.
  const uint8_t* truncations() const { return truncated_.data(); }
  const float* final_observations() const { return final_obs_.data(); }
  const EpisodeEnd& episode_end(int i) const { return ends_[i]; }
  const ReachEnv& env(int i) const { return *envs_[i]; }
  long total_steps() const { return total_steps_; }

  // Exact state of every environment for checkpoints.
  void save(BinaryWriter* w) const;
  void load(BinaryReader* r);

 private:
  void reset_env(int i);
  void observe(int i, float* out);

  VecEnvOptions options_;
  ThreadPool* pool_;
  int obs_dim_;
  std::vector<std::unique_ptr<ReachEnv>> envs_;
  std::vector<ObsState> obs_state_;
  std::vector<uint64_t> episode_counter_;
  std::vector<float> obs_, final_obs_, rewards_;
  std::vector<uint8_t> dones_, truncated_;
  std::vector<EpisodeEnd> ends_;
  long total_steps_ = 0;
};

}  // namespace evade
