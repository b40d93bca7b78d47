#include "sim/vec_env.hpp"

#include <algorithm>
#include <stdexcept>

namespace evade {

VecEnv::VecEnv(std::shared_ptr<const SimModel> model, VecEnvOptions options, ThreadPool* pool)
    : options_(options), pool_(pool), obs_dim_(obs_layout_info(options.layout).dim) {
  if (options_.num_envs < 1) throw std::invalid_argument("VecEnv: num_envs must be >= 1");
  const int n = options_.num_envs;
  for (int i = 0; i < n; ++i) envs_.push_back(std::make_unique<ReachEnv>(model, options_.env));
  obs_state_.resize(n);
  episode_counter_.assign(n, 0);
  obs_.assign(static_cast<size_t>(n) * obs_dim_, 0.0f);
  final_obs_ = obs_;
  rewards_.assign(n, 0.0f);
  dones_.assign(n, 0);
  truncated_.assign(n, 0);
  ends_.resize(n);
  pool_->parallel_for(n, [&](int i, int) {
    reset_env(i);
    observe(i, &obs_[static_cast<size_t>(i) * obs_dim_]);
  });
}

void VecEnv::reset_env(int i) {
  const uint64_t index = (static_cast<uint64_t>(i) << 32) | episode_counter_[i]++;
  Rng rng = episode_rng(options_.seed, index);
  envs_[i]->reset(sample_episode(options_.dataset, rng));
  obs_state_reset(&obs_state_[i]);
}

void VecEnv::observe(int i, float* out) {
  FkResult<float> fk;
  build_observation(options_.layout, envs_[i]->inputs(), &obs_state_[i], out, &fk);
}

void VecEnv::step(const float* actions) {
  pool_->parallel_for(size(), [&](int i, int) {
    float a[kActionDim];
    double ad[kActionDim];
    for (int j = 0; j < kActionDim; ++j) {
      a[j] = std::clamp(actions[static_cast<size_t>(i) * kActionDim + j], -1.0f, 1.0f);
      ad[j] = a[j];
    }
    obs_state_record_action(&obs_state_[i], a);
    ReachEnv& env = *envs_[i];
    const StepResult r = env.step_action(ad);
    rewards_[i] = static_cast<float>(r.reward);
    float* obs = &obs_[static_cast<size_t>(i) * obs_dim_];
    observe(i, obs);
    dones_[i] = r.outcome != Outcome::kRunning;
    truncated_[i] = r.outcome == Outcome::kTimeout;
    if (dones_[i]) {
      ends_[i] = {r.outcome, env.steps(), env.episode_return()};
      std::copy(obs, obs + obs_dim_, &final_obs_[static_cast<size_t>(i) * obs_dim_]);
      reset_env(i);
      observe(i, obs);
    }
  });
  total_steps_ += size();
}

void VecEnv::save(BinaryWriter* w) const {
  w->put(options_.num_envs);
  for (int i = 0; i < size(); ++i) envs_[i]->save(w);
  w->put_vector(obs_state_);
  w->put_vector(episode_counter_);
  w->put_vector(obs_);
  w->put(total_steps_);
}

void VecEnv::load(BinaryReader* r) {
  if (r->get<int>() != options_.num_envs)
    throw std::runtime_error("checkpoint: number of environments differs");
  for (int i = 0; i < size(); ++i) envs_[i]->load(r);
  r->get_array(obs_state_.data(), obs_state_.size());
  r->get_array(episode_counter_.data(), episode_counter_.size());
  r->get_array(obs_.data(), obs_.size());
  total_steps_ = r->get<long>();
}

}  // namespace evade
