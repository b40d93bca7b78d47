// TrainConfig: everything a SAC training run depends on, read from a JSON file under configs/.
// Unknown keys and out-of-range values are refused with the file and key in the message.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "evade/runtime/observation_layout.hpp"
#include "sim/obstacle_motion.hpp"
#include "sim/reach_env.hpp"

namespace evade::sac {

struct TrainConfig {
  std::string name = "run";
  uint64_t seed = 1;  // training seeds must stay below the evaluation base 1e9
  Dataset dataset = Dataset::kCombined;
  ObsLayout obs_layout = ObsLayout::kPaper;
  int num_envs = 10;
  long total_steps = 3000000;  // environment steps (all environments together)
  std::vector<int> hidden = {512, 256};
  long buffer_size = 1000000;
  long learning_starts = 10000;  // uniform random actions before this many steps
  // Demonstrations instead of uniform random actions before learning_starts: a controller spec
  // as for `evade eval` (e.g. "apf:models/apf_combined.json"); empty = SB3's uniform actions.
  std::string demo_controller;
  double demo_noise = 0.1;         // std of the Gaussian added to each demonstrated action
  long bc_updates = 0;             // behaviour-cloning steps of the actor on the demonstrations
  long critic_warmup_updates = 0;  // then critic-only SAC steps, before the normal updates
  // Weight of the behaviour-cloning term on a batch of demonstrations in every actor step
  // (TD3+BC-style, relative to the batch's mean |Q|); 0 = plain SAC after the warm-up.
  double bc_weight = 0.0;
  double reward_scale = 1.0;  // rewards are multiplied by this before they enter the buffer
  // Clip the critics' bootstrap values at the largest return eq. 3 allows (see SacOptions::
  // max_return); false = SB3, no clipping.
  bool clip_q_targets = false;
  int batch_size = 256;
  double gamma = 0.99;
  double tau = 0.005;
  double lr = 3e-4;
  int gradient_steps = 1;  // per vector step (num_envs environment steps)
  double target_entropy = -6.0;
  double init_log_alpha = 0.0;
  bool obs_norm = false;
  RewardWeights reward;
  bool obstacle = true;  // false: obstacle parked far away (reaching-only sanity runs)
  // How the obstacle is measured in training (sim/perception.hpp): a profile, keys, or ranges
  // drawn per episode, e.g. "rate=15..100,latency=0..0.12,noise=0.005..0.015,dropout=0..0.1".
  std::string perception = "ideal";
  // Start from another run's networks.bin / checkpoint.bin (networks, entropy coefficient,
  // normaliser; same hidden widths, observation size and obs_norm): fine-tuning. Its actor then
  // collects the first learning_starts steps (no updates yet) instead of uniform actions.
  std::string init_from;
  // The safety filter in the loop: a parameter file (models/safety_filter_planning.json) whose
  // filter runs between the actor's action and the environment, as `policy+filter:` runs it in
  // evaluation. The buffer keeps the actor's action: the filter is part of the environment it
  // learns. Empty = off (the action goes to the environment unchanged).
  std::string safety_filter;
  // With safety_filter: subtracted from a step's reward per unit of the mean squared change the
  // filter made to the action (0 when it passed the action through), so that the agent does not
  // learn to lean on the filter's brakes. 0 = none.
  double safety_filter_penalty = 0.0;
  long checkpoint_every = 100000;  // environment steps
  long log_every = 5000;           // environment steps between metrics rows
  int threads = 2;                 // environment workers
  int gemm_threads = 1;            // OpenMP threads for Eigen's GEMMs in the update (1 = serial)
  // The update's matrix products: "fp32" (Eigen), "bf16" (bf16 inputs, fp32 sums and master
  // weights, on oneDNN: sac/bf16_matmul.hpp) or "auto" (bf16 where the CPU has native bf16,
  // AVX512-BF16 or AMX, else fp32; the run's log says which).
  std::string update_precision = "fp32";

  std::string to_json() const;
};

// Parses a config file; throws std::runtime_error naming the file and the offending key.
TrainConfig load_train_config(const std::string& path);
TrainConfig parse_train_config(const std::string& json_text, const std::string& source);

}  // namespace evade::sac
