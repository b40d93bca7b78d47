// Trainer: the SAC training loop on the vectorised benchmark environment (SB3 off-policy loop:
// one vector step of all environments, then gradient_steps updates), with metrics, checkpoints,
// resume and export of the actor as a model file.
//
// Run directory layout (runs/NAME/):
//   config.json          the config the run was started with
//   metrics.csv          one row every log_every environment steps (columns in trainer.cpp)
//   checkpoint.bin       full state: networks, optimisers, entropy coefficient, normaliser, RNGs,
//                        counters, episode window, replay buffer and every environment mid-episode
//   networks.bin         the same without replay buffer and environments (small; commit it when a
//                        run must outlive its machine)
//   policy.safetensors   the actor at the last checkpoint (deterministic controller)
// Every file is written to a temporary name and renamed, so a kill never leaves a corrupt one.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <string>

#include "controllers/controller.hpp"
#include "evade/model_file/policy_model.hpp"
#include "sac/obs_normalizer.hpp"
#include "sac/replay_buffer.hpp"
#include "sac/sac_agent.hpp"
#include "sac/train_config.hpp"
#include "sac/training_filter.hpp"
#include "sim/vec_env.hpp"

namespace evade::sac {

// Thrown when a loss or weight turns NaN/Inf; the last good checkpoint is left in place.
struct TrainingDiverged : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct EpisodeStat {
  double episode_return;
  int steps;
  Outcome outcome;
};

class Trainer {
 public:
  Trainer(TrainConfig config, std::string run_dir, std::shared_ptr<const SimModel> model);

  // Loads run_dir/checkpoint.bin (or, if absent, networks.bin: the replay buffer and the
  // environments' episodes in progress are then lost; see docs/sac.md).
  void resume();
  // Trains until config.total_steps environment steps, or until stop() returns true (checked
  // every vector step; a checkpoint is written before returning in that case).
  void run(const std::function<bool()>& stop = {});

  PolicyModel export_policy() const;
  void write_checkpoint();

  long steps() const { return steps_; }
  long updates() const { return updates_; }
  const SacAgent<float>& agent() const { return agent_; }
  // For tests that need to break the networks (divergence handling).
  SacAgent<float>& mutable_agent() { return agent_; }
  const std::deque<EpisodeStat>& recent_episodes() const { return recent_; }
  const TrainingFilter* filter() const { return filter_.get(); }  // null without safety_filter

 private:
  void save_state(BinaryWriter* w, bool full) const;
  // networks_only: agent, entropy coefficient and normaliser from either kind of checkpoint of a
  // compatible config (init_from); the counters, RNGs and episodes stay this run's.
  void load_state(BinaryReader* r, bool full, bool networks_only = false);
  void check_init_compatible(const TrainConfig& from) const;
  void log_row();
  void progress_line(bool force);
  double window_rate(double t) const;  // steps/s since rate_window_start_, at time t
  // Actions for one vector step before learning_starts: uniform, or the demonstrator's.
  void warmup_actions(Mat<float>* actions);
  // Behaviour cloning, then critic warm-up, on the demonstrations (once, at learning_starts).
  void pretrain_on_demonstrations();

  TrainConfig config_;
  std::string run_dir_;
  ThreadPool pool_;
  VecEnv venv_;
  SacAgent<float> agent_;
  ReplayBuffer replay_;
  ReplayBuffer demo_buffer_;  // the demonstrations alone, for the behaviour-cloning term
  ObsNormalizer normalizer_;
  Rng action_rng_, replay_rng_, noise_rng_;
  std::vector<std::unique_ptr<Controller>> demos_;  // one per environment, or none
  std::unique_ptr<TrainingFilter> filter_;          // config safety_filter, or none
  long steps_ = 0, updates_ = 0, episodes_ = 0;
  double wall_time_s_ = 0;          // accumulated over resumes
  std::deque<EpisodeStat> recent_;  // last 50 episodes (the paper's log interval)
  // Means of the losses since the last metrics row.
  double sum_critic_ = 0, sum_actor_ = 0, sum_alpha_loss_ = 0, sum_q_ = 0;
  long loss_count_ = 0;
  double last_alpha_ = 1.0;
  long next_log_ = 0, next_checkpoint_ = 0;
  double session_start_ = 0, last_progress_ = -1e9;  // wall_time_s_ counts from session_start_
  // Steps per second over the last metrics interval (a checkpoint's write time included).
  double rate_window_start_ = 0, steps_per_s_ = 0;
  long rate_window_steps_ = 0;
};

}  // namespace evade::sac
