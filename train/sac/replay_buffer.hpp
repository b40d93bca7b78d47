// ReplayBuffer: preallocated float32 ring buffer of transitions (SB3's ReplayBuffer with
// handle_timeout_termination: episodes cut by the time limit are stored as not done, so their
// value is bootstrapped from the final observation).
#pragma once

#include <cstdint>
#include <vector>

#include "common/binary_io.hpp"
#include "sac/sac_agent.hpp"
#include "sim/rng.hpp"

namespace evade::sac {

class ReplayBuffer {
 public:
  ReplayBuffer(long capacity, int obs_dim, int act_dim)
      : capacity_(capacity),
        obs_dim_(obs_dim),
        act_dim_(act_dim),
        obs_(static_cast<size_t>(capacity) * obs_dim),
        next_obs_(obs_.size()),
        act_(static_cast<size_t>(capacity) * act_dim),
        reward_(capacity),
        done_(capacity) {}

  void add(const float* obs, const float* act, float reward, const float* next_obs, bool terminal) {
    const size_t i = static_cast<size_t>(head_);
    std::copy(obs, obs + obs_dim_, &obs_[i * obs_dim_]);
    std::copy(next_obs, next_obs + obs_dim_, &next_obs_[i * obs_dim_]);
    std::copy(act, act + act_dim_, &act_[i * act_dim_]);
    reward_[i] = reward;
    done_[i] = terminal ? 1.0f : 0.0f;
    head_ = (head_ + 1) % capacity_;
    if (size_ < capacity_) ++size_;
  }

  long size() const { return size_; }
  long capacity() const { return capacity_; }

  // Uniform sample with replacement (as SB3), raw (unnormalised) observations.
  void sample(int batch, Rng& rng, SacBatch<float>* out) const {
    out->obs.resize(obs_dim_, batch);
    out->next_obs.resize(obs_dim_, batch);
    out->act.resize(act_dim_, batch);
    out->reward.resize(batch);
    out->done.resize(batch);
    for (int k = 0; k < batch; ++k) {
      const size_t i = static_cast<size_t>(rng.below(static_cast<uint64_t>(size_)));
      std::copy(&obs_[i * obs_dim_], &obs_[(i + 1) * obs_dim_], out->obs.col(k).data());
      std::copy(&next_obs_[i * obs_dim_], &next_obs_[(i + 1) * obs_dim_],
                out->next_obs.col(k).data());
      std::copy(&act_[i * act_dim_], &act_[(i + 1) * act_dim_], out->act.col(k).data());
      out->reward[k] = reward_[i];
      out->done[k] = done_[i];
    }
  }

  void save(BinaryWriter* w) const {
    w->put(capacity_);
    w->put(head_);
    w->put(size_);
    // Only the filled part: a young run's checkpoint stays small.
    const size_t n = static_cast<size_t>(size_);
    w->put_array(obs_.data(), n * obs_dim_);
    w->put_array(next_obs_.data(), n * obs_dim_);
    w->put_array(act_.data(), n * act_dim_);
    w->put_array(reward_.data(), n);
    w->put_array(done_.data(), n);
  }
  void load(BinaryReader* r) {
    if (r->get<long>() != capacity_)
      throw std::runtime_error("checkpoint: replay buffer capacity differs from the config");
    head_ = r->get<long>();
    size_ = r->get<long>();
    if (size_ < 0 || size_ > capacity_ || head_ < 0 || head_ >= capacity_)
      throw std::runtime_error("checkpoint: replay buffer counters out of range");
    const size_t n = static_cast<size_t>(size_);
    r->get_array(obs_.data(), n * obs_dim_);
    r->get_array(next_obs_.data(), n * obs_dim_);
    r->get_array(act_.data(), n * act_dim_);
    r->get_array(reward_.data(), n);
    r->get_array(done_.data(), n);
  }

 private:
  long capacity_;
  int obs_dim_, act_dim_;
  std::vector<float> obs_, next_obs_, act_, reward_, done_;
  long head_ = 0, size_ = 0;
};

}  // namespace evade::sac
