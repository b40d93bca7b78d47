#include "sac/trainer.hpp"

#include <unistd.h>
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "evade/build_info.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "sac/sac_checkpoint.hpp"

namespace evade::sac {

namespace {

constexpr int kStatWindow = 50;  // the paper's log interval: the 50 most recent episodes
constexpr uint64_t kCheckpointMagic = 0x3150434b45444156ull;  // "VADEKCP1"
const char* kMetricsHeader =
    "steps,episodes,updates,wall_time_s,steps_per_s,ep_return_mean,success_rate,ep_length_mean,"
    "collision_rate,"
    "critic_loss,actor_loss,alpha,alpha_loss,mean_q\n";

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void write_atomic(const std::string& path, const void* data, size_t size) {
  const std::string tmp = path + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot open '" + tmp + "' for writing");
  const bool ok =
      std::fwrite(data, 1, size, f) == size && std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  std::fclose(f);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write '" + path + "'");
  }
}

std::vector<uint8_t> read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open '" + path + "'");
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), {});
}

SacOptions sac_options(const TrainConfig& c) {
  SacOptions o;
  o.obs_dim = obs_layout_info(c.obs_layout).dim;
  o.act_dim = kActionDim;
  o.hidden = c.hidden;
  o.gamma = c.gamma;
  o.tau = c.tau;
  o.lr = c.lr;
  o.target_entropy = c.target_entropy;
  o.init_log_alpha = c.init_log_alpha;
  if (c.clip_q_targets) o.max_return = c.reward_scale * max_discounted_return(c.reward, c.gamma);
  o.bf16_products = c.update_precision == "bf16" ||
                    (c.update_precision == "auto" && bf16_matmul_built() && cpu_has_native_bf16());
  return o;
}

VecEnvOptions venv_options(const TrainConfig& c) {
  VecEnvOptions o;
  o.num_envs = c.num_envs;
  o.seed = c.seed;
  o.dataset = c.dataset;
  o.layout = c.obs_layout;
  o.env.reward = c.reward;
  o.env.obstacle = c.obstacle;
  o.env.perception = parse_perception(c.perception);
  return o;
}

bool finite(const SacLosses& l) {
  return std::isfinite(l.critic) && std::isfinite(l.actor) && std::isfinite(l.alpha_loss) &&
         std::isfinite(l.alpha);
}

}  // namespace

Trainer::Trainer(TrainConfig config, std::string run_dir, std::shared_ptr<const SimModel> model)
    : config_(std::move(config)),
      run_dir_(std::move(run_dir)),
      pool_(config_.threads),
      venv_(model, venv_options(config_), &pool_),
      replay_(config_.buffer_size, obs_layout_info(config_.obs_layout).dim, kActionDim),
      demo_buffer_(config_.demo_controller.empty() ? 1 : config_.learning_starts,
                   obs_layout_info(config_.obs_layout).dim, kActionDim),
      normalizer_(obs_layout_info(config_.obs_layout).dim, kDefaultObsNormEps, kDefaultObsClip),
      action_rng_(Rng::stream(config_.seed, 0xAC71)),
      replay_rng_(Rng::stream(config_.seed, 0x5A3B)),
      noise_rng_(Rng::stream(config_.seed, 0xE951)) {
  Rng init = Rng::stream(config_.seed, 0x1417);
  agent_ = SacAgent<float>(sac_options(config_), init);
  agent_.set_pool(&pool_);  // the twin critics on the environment workers' threads
  if (config_.clip_q_targets)
    std::fprintf(stderr, "[%s] bootstrap values clipped at the return bound %.4g\n",
                 config_.name.c_str(), agent_.options.max_return);
  Eigen::setNbThreads(config_.gemm_threads);
  if (config_.update_precision != "fp32")
    std::fprintf(stderr, "[%s] update products: %s (update_precision \"%s\"%s)\n",
                 config_.name.c_str(), agent_.options.bf16_products ? "bf16" : "fp32",
                 config_.update_precision.c_str(),
                 agent_.options.bf16_products && !cpu_has_native_bf16()
                     ? "; this CPU has no native bf16: oneDNN emulates it, slower than fp32"
                     : (agent_.options.bf16_products ? "" : "; this CPU has no native bf16"));
  std::filesystem::create_directories(run_dir_);
  const std::string cfg = config_.to_json() + "\n";
  write_atomic(run_dir_ + "/config.json", cfg.data(), cfg.size());
  next_log_ = config_.log_every;
  next_checkpoint_ = config_.checkpoint_every;
  if (config_.obs_norm) normalizer_.update(venv_.observations(), venv_.size());
  if (!config_.safety_filter.empty()) {
    filter_ = std::make_unique<TrainingFilter>(config_.safety_filter, venv_.size());
    std::fprintf(stderr, "[%s] safety filter in the loop: %s\n", config_.name.c_str(),
                 config_.safety_filter.c_str());
  }
  if (!config_.demo_controller.empty()) {
    ControllerFactory factory;
    try {
      factory = make_controller_factory(config_.demo_controller);
    } catch (const std::exception& e) {
      throw std::runtime_error("config 'demo_controller': " + std::string(e.what()));
    }
    for (int i = 0; i < venv_.size(); ++i) {
      demos_.push_back(factory());
      demos_.back()->reset();
    }
  }
  if (!config_.init_from.empty()) {
    const std::vector<uint8_t> bytes = read_all(config_.init_from);
    BinaryReader r(bytes.data(), bytes.size(), config_.init_from);
    load_state(&r, false, /*networks_only=*/true);
    std::fprintf(stderr, "[%s] networks, entropy coefficient and normaliser from %s\n",
                 config_.name.c_str(), config_.init_from.c_str());
  }
}

void Trainer::check_init_compatible(const TrainConfig& from) const {
  auto refuse = [&](const std::string& key, const std::string& theirs, const std::string& ours) {
    throw std::runtime_error("config 'init_from': " + config_.init_from + " was trained with " +
                             key + " " + theirs + ", this config has " + ours);
  };
  if (obs_layout_info(from.obs_layout).dim != obs_layout_info(config_.obs_layout).dim)
    refuse("obs_layout", obs_layout_info(from.obs_layout).name,
           obs_layout_info(config_.obs_layout).name);
  if (from.hidden != config_.hidden) refuse("hidden", "other widths", "these");
  if (from.obs_norm != config_.obs_norm)
    refuse("obs_norm", from.obs_norm ? "true" : "false", config_.obs_norm ? "true" : "false");
}

void Trainer::warmup_actions(Mat<float>* actions) {
  if (demos_.empty()) {
    for (Eigen::Index k = 0; k < actions->size(); ++k)
      actions->data()[k] = static_cast<float>(action_rng_.uniform(-1, 1));
    return;
  }
  for (int i = 0; i < venv_.size(); ++i) {
    double qdot[ur5e::kNumJoints];
    demos_[i]->step(venv_.env(i).inputs(), qdot);
    for (int j = 0; j < kActionDim; ++j) {
      const double a = qdot[j] / spec::kActionScale + config_.demo_noise * action_rng_.normal();
      (*actions)(j, i) = static_cast<float>(std::min(1.0, std::max(-1.0, a)));
    }
  }
}

void Trainer::pretrain_on_demonstrations() {
  SacBatch<float> batch;
  const int A = kActionDim, B = config_.batch_size;
  Mat<float> eps_pi(A, B), eps_next(A, B);
  const auto sample = [&] {
    demo_buffer_.sample(B, replay_rng_, &batch);
    if (config_.obs_norm) {
      normalizer_.normalize(batch.obs.data(), batch.obs.cols());
      normalizer_.normalize(batch.next_obs.data(), batch.next_obs.cols());
    }
  };
  double loss = 0;
  for (long k = 1; k <= config_.bc_updates; ++k) {
    sample();
    loss += agent_.bc_update(batch.obs, batch.act);
    if (k % 1000 == 0 || k == config_.bc_updates) {
      std::fprintf(stderr, "[%s] behaviour cloning %ld/%ld  nll %.4f\n", config_.name.c_str(), k,
                   config_.bc_updates, loss / (k % 1000 == 0 ? 1000 : k % 1000));
      loss = 0;
    }
  }
  for (long k = 1; k <= config_.critic_warmup_updates; ++k) {
    sample();
    for (Eigen::Index n = 0; n < eps_pi.size(); ++n)
      eps_pi.data()[n] = static_cast<float>(noise_rng_.normal());
    for (Eigen::Index n = 0; n < eps_next.size(); ++n)
      eps_next.data()[n] = static_cast<float>(noise_rng_.normal());
    const SacLosses l = agent_.update(batch, eps_pi, eps_next, /*train_actor=*/false);
    if (!finite(l)) throw TrainingDiverged("non-finite critic loss in the critic warm-up");
    loss += l.critic;
    if (k % 1000 == 0 || k == config_.critic_warmup_updates) {
      std::fprintf(stderr, "[%s] critic warm-up %ld/%ld  loss %.4g  mean Q %.4g\n",
                   config_.name.c_str(), k, config_.critic_warmup_updates,
                   loss / (k % 1000 == 0 ? 1000 : k % 1000), l.mean_q);
      loss = 0;
    }
  }
  updates_ += config_.bc_updates + config_.critic_warmup_updates;
}

void Trainer::save_state(BinaryWriter* w, bool full) const {
  w->put(kCheckpointMagic);
  w->put<int>(full ? 1 : 0);
  w->put_string(config_.to_json());
  w->put(steps_);
  w->put(updates_);
  w->put(episodes_);
  w->put(wall_time_s_);
  w->put(next_log_);
  w->put(next_checkpoint_);
  w->put(last_alpha_);
  w->put(action_rng_);
  w->put(replay_rng_);
  w->put(noise_rng_);
  w->put_vector(std::vector<EpisodeStat>(recent_.begin(), recent_.end()));
  save_agent(agent_, w);
  normalizer_.save(w);
  if (full) {
    replay_.save(w);
    if (!demos_.empty()) demo_buffer_.save(w);
    venv_.save(w);
    if (filter_) filter_->save(w);
  }
}

void Trainer::load_state(BinaryReader* r, bool full, bool networks_only) {
  if (r->get<uint64_t>() != kCheckpointMagic)
    throw std::runtime_error("not an evade checkpoint (bad magic)");
  const bool is_full = r->get<int>() == 1;
  if (!networks_only && is_full != full) throw std::runtime_error("checkpoint kind mismatch");
  // Compared after parsing, so keys added since the checkpoint was written take their defaults.
  const std::string cfg = r->get_string();
  const TrainConfig written = parse_train_config(cfg, "checkpoint config");
  if (!networks_only && written.to_json() != config_.to_json())
    throw std::runtime_error("checkpoint was written with a different config:\n" + cfg);
  if (networks_only) check_init_compatible(written);
  // Networks only (init_from): the counters, RNG states and episode window stay this run's.
  long counters[3];  // steps, updates, episodes
  for (long& c : counters) c = r->get<long>();
  const double wall_time = r->get<double>();
  const long next_log = r->get<long>(), next_checkpoint = r->get<long>();
  const double last_alpha = r->get<double>();
  Rng rngs[3] = {Rng(0), Rng(0), Rng(0)};  // action, replay, noise
  for (Rng& g : rngs) r->get_into(&g);
  const std::vector<EpisodeStat> recent = r->get_vector<EpisodeStat>();
  load_agent(&agent_, r);
  normalizer_.load(r);
  last_alpha_ = last_alpha;
  if (networks_only) return;
  steps_ = counters[0];
  updates_ = counters[1];
  episodes_ = counters[2];
  wall_time_s_ = wall_time;
  next_log_ = next_log;
  next_checkpoint_ = next_checkpoint;
  action_rng_ = rngs[0];
  replay_rng_ = rngs[1];
  noise_rng_ = rngs[2];
  recent_.assign(recent.begin(), recent.end());
  if (full) {
    replay_.load(r);
    if (!demos_.empty()) demo_buffer_.load(r);
    venv_.load(r);
    if (filter_) filter_->load(r);
  }
  if (!r->at_end()) throw std::runtime_error("checkpoint has trailing bytes");
}

void Trainer::resume() {
  const std::string full = run_dir_ + "/checkpoint.bin", nets = run_dir_ + "/networks.bin";
  const bool have_full = std::filesystem::exists(full);
  const std::string path = have_full ? full : nets;
  const std::vector<uint8_t> bytes = read_all(path);
  BinaryReader r(bytes.data(), bytes.size(), path);
  load_state(&r, have_full);
  if (!have_full) {
    std::fprintf(
        stderr,
        "resume: %s has no replay buffer or environment state; refilling the buffer from the "
        "current policy (the run is no longer bit-identical to an uninterrupted one)\n",
        nets.c_str());
  }
  // Metrics rows written after the checkpoint would be duplicated: drop them.
  const std::string metrics = run_dir_ + "/metrics.csv";
  std::ifstream in(metrics);
  std::string kept = kMetricsHeader, line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (!line.empty() && std::stol(line.substr(0, line.find(','))) <= steps_) kept += line + "\n";
  }
  write_atomic(metrics, kept.data(), kept.size());
  std::fprintf(stderr, "resume: %s at %ld steps, %ld updates\n", path.c_str(), steps_, updates_);
}

PolicyModel Trainer::export_policy() const {
  PolicyModel m;
  const ObsLayoutInfo& info = obs_layout_info(config_.obs_layout);
  m.layout_name = info.name;
  m.obs_dim = info.dim;
  m.act_dim = kActionDim;
  m.hidden = config_.hidden;
  for (const Linear<float>& l : agent_.actor_latent.layers) {
    std::vector<float> w(static_cast<size_t>(l.W.size()));
    for (Eigen::Index r = 0; r < l.W.rows(); ++r)
      for (Eigen::Index c = 0; c < l.W.cols(); ++c) w[r * l.W.cols() + c] = l.W(r, c);
    m.weights.push_back(w);
    m.biases.emplace_back(l.b.data(), l.b.data() + l.b.size());
  }
  const Linear<float>& head = agent_.actor_head.layers[0];
  const Eigen::Index H = head.W.cols();
  for (int j = 0; j < kActionDim; ++j) {
    for (Eigen::Index c = 0; c < H; ++c) {
      m.mu_w.push_back(head.W(j, c));
      m.log_std_w.push_back(head.W(kActionDim + j, c));
    }
    m.mu_b.push_back(head.b(j));
    m.log_std_b.push_back(head.b(kActionDim + j));
  }
  if (config_.obs_norm) {
    m.has_obs_norm = true;
    for (double v : normalizer_.mean()) m.obs_mean.push_back(static_cast<float>(v));
    for (double v : normalizer_.var()) m.obs_var.push_back(static_cast<float>(v));
    m.obs_norm_eps = normalizer_.eps();
    m.obs_clip = normalizer_.clip();
  }
  m.training_config_json = config_.to_json();
  m.git_commit = build_info::kGitCommit;
  return m;
}

void Trainer::write_checkpoint() {
  for (const Mlp<float>* net : {&agent_.actor_latent, &agent_.actor_head, &agent_.q1, &agent_.q2})
    for (const Linear<float>& l : net->layers)
      if (!l.W.allFinite() || !l.b.allFinite())
        throw TrainingDiverged("non-finite weights at step " + std::to_string(steps_) +
                               "; the last good checkpoint is kept");
  const PolicyModel policy = export_policy();
  write_policy_model_atomic(run_dir_ + "/policy.safetensors", policy);
  // Every export is kept (a few hundred KB each): SAC's last policy is not always its best, so
  // the shipped one is chosen among them on validation seeds (scripts/validate_snapshots.py).
  char name[64];
  std::snprintf(name, sizeof name, "/snapshots/policy_%09ld.safetensors", steps_);
  std::filesystem::create_directories(run_dir_ + "/snapshots");
  write_policy_model_atomic(run_dir_ + name, policy);
  BinaryWriter nets;
  save_state(&nets, false);
  write_atomic(run_dir_ + "/networks.bin", nets.bytes().data(), nets.bytes().size());
  BinaryWriter full;
  save_state(&full, true);
  write_atomic(run_dir_ + "/checkpoint.bin", full.bytes().data(), full.bytes().size());
}

void Trainer::log_row() {
  const std::string path = run_dir_ + "/metrics.csv";
  const bool fresh = !std::filesystem::exists(path);
  double ret = 0, success = 0, length = 0, collision = 0;
  for (const EpisodeStat& e : recent_) {
    ret += e.episode_return;
    success += e.outcome == Outcome::kSuccess;
    collision += is_collision(e.outcome);
    length += e.steps;
  }
  const double n = recent_.empty() ? 1.0 : static_cast<double>(recent_.size());
  const double lc = loss_count_ ? static_cast<double>(loss_count_) : 1.0;
  const double t = now_s();
  steps_per_s_ = window_rate(t);
  rate_window_start_ = t;
  rate_window_steps_ = steps_;
  char row[512];
  std::snprintf(row, sizeof row,
                "%ld,%ld,%ld,%.1f,%.1f,%.4f,%.4f,%.2f,%.4f,%.6g,%.6g,%.6g,%.6g,%.6g\n", steps_,
                episodes_, updates_, wall_time_s_ + (t - session_start_), steps_per_s_, ret / n,
                success / n, length / n, collision / n, sum_critic_ / lc, sum_actor_ / lc,
                last_alpha_, sum_alpha_loss_ / lc, sum_q_ / lc);
  std::ofstream f(path, std::ios::app);
  if (fresh) f << kMetricsHeader;
  f << row;
  if (!f) throw std::runtime_error("cannot append to '" + path + "'");
  sum_critic_ = sum_actor_ = sum_alpha_loss_ = sum_q_ = 0;
  loss_count_ = 0;
}

double Trainer::window_rate(double t) const {
  return (steps_ - rate_window_steps_) / std::max(t - rate_window_start_, 1e-9);
}

void Trainer::progress_line(bool force) {
  const double t = now_s();
  if (!force && t - last_progress_ < 2.0) return;
  last_progress_ = t;
  // The rate of the last metrics interval; before the first row, the rate so far.
  const double rate = steps_per_s_ > 0 ? steps_per_s_ : window_rate(t);
  const double eta = rate > 0 ? (config_.total_steps - steps_) / rate : 0;
  double success = 0, ret = 0;
  for (const EpisodeStat& e : recent_) {
    success += e.outcome == Outcome::kSuccess;
    ret += e.episode_return;
  }
  const double n = recent_.empty() ? 1.0 : static_cast<double>(recent_.size());
  std::fprintf(stderr,
               "%s[%s] %ld/%ld steps  %.0f steps/s  ETA %dh%02dm  success(50) %.0f%%  return(50) "
               "%.1f  alpha %.3g%s",
               isatty(2) ? "\r" : "", config_.name.c_str(), steps_, config_.total_steps, rate,
               static_cast<int>(eta / 3600), static_cast<int>(eta / 60) % 60, 100 * success / n,
               ret / n, last_alpha_, isatty(2) ? "   " : "\n");
  std::fflush(stderr);
}

void Trainer::run(const std::function<bool()>& stop) {
  session_start_ = rate_window_start_ = now_s();
  rate_window_steps_ = steps_;
  const int N = venv_.size(), D = venv_.obs_dim(), A = kActionDim;
  Mat<float> obs_batch(D, N), actions(A, N), eps(A, N), executed(A, N);
  std::vector<float> obs_before(static_cast<size_t>(N) * D);
  SacBatch<float> batch, demo_batch;
  Mat<float> eps_pi(A, config_.batch_size), eps_next(A, config_.batch_size);
  while (steps_ < config_.total_steps) {
    std::copy(venv_.observations(), venv_.observations() + N * D, obs_before.begin());
    // Warming up: uniform or demonstrated actions; a run from init_from collects with its actor.
    const bool warming_up = steps_ < config_.learning_starts && config_.init_from.empty();
    if (warming_up) {
      warmup_actions(&actions);
    } else {
      std::copy(obs_before.begin(), obs_before.end(), obs_batch.data());
      if (config_.obs_norm) normalizer_.normalize(obs_batch.data(), N);
      for (Eigen::Index k = 0; k < eps.size(); ++k)
        eps.data()[k] = static_cast<float>(action_rng_.normal());
      ActorPass<float> pass;
      agent_.actor_forward(obs_batch, eps, &pass);
      actions = pass.action;
    }
    if (filter_) {  // the buffer keeps `actions`: the filter is part of the environment
      filter_->apply(venv_, actions, &executed);
      venv_.step(executed.data());
    } else {
      venv_.step(actions.data());
    }
    if (config_.obs_norm) normalizer_.update(venv_.observations(), N);
    for (int i = 0; i < N; ++i) {
      const bool done = venv_.dones()[i];
      const float* next = done ? venv_.final_observations() + i * D : venv_.observations() + i * D;
      double r = venv_.rewards()[i];
      if (filter_)
        r -= config_.safety_filter_penalty * TrainingFilter::change(actions, executed, i);
      const float reward = static_cast<float>(config_.reward_scale * r);
      const bool terminal = done && !venv_.truncations()[i];
      replay_.add(&obs_before[i * D], actions.col(i).data(), reward, next, terminal);
      if (warming_up && !demos_.empty())
        demo_buffer_.add(&obs_before[i * D], actions.col(i).data(), reward, next, terminal);
      if (done) {
        if (warming_up && !demos_.empty()) demos_[i]->reset();
        if (filter_) filter_->reset(i);
        const EpisodeEnd& e = venv_.episode_end(i);
        recent_.push_back({e.episode_return, e.steps, e.outcome});
        if (static_cast<int>(recent_.size()) > kStatWindow) recent_.pop_front();
        ++episodes_;
      }
    }
    steps_ += N;

    if (steps_ >= config_.learning_starts && updates_ == 0 && !demos_.empty() &&
        replay_.size() >= config_.batch_size)
      pretrain_on_demonstrations();
    if (steps_ >= config_.learning_starts && replay_.size() >= config_.batch_size) {
      for (int g = 0; g < config_.gradient_steps; ++g) {
        replay_.sample(config_.batch_size, replay_rng_, &batch);
        if (config_.obs_norm) {
          normalizer_.normalize(batch.obs.data(), batch.obs.cols());
          normalizer_.normalize(batch.next_obs.data(), batch.next_obs.cols());
        }
        for (Eigen::Index k = 0; k < eps_pi.size(); ++k)
          eps_pi.data()[k] = static_cast<float>(noise_rng_.normal());
        for (Eigen::Index k = 0; k < eps_next.size(); ++k)
          eps_next.data()[k] = static_cast<float>(noise_rng_.normal());
        const bool bc = config_.bc_weight > 0 && demo_buffer_.size() >= config_.batch_size;
        if (bc) {
          demo_buffer_.sample(config_.batch_size, replay_rng_, &demo_batch);
          if (config_.obs_norm) normalizer_.normalize(demo_batch.obs.data(), demo_batch.obs.cols());
        }
        const SacLosses l = agent_.update(batch, eps_pi, eps_next, true, bc ? &demo_batch : nullptr,
                                          config_.bc_weight);
        if (!finite(l))
          throw TrainingDiverged("non-finite loss at step " + std::to_string(steps_) + " (critic " +
                                 std::to_string(l.critic) + ", actor " + std::to_string(l.actor) +
                                 ", alpha " + std::to_string(l.alpha) +
                                 "); the last good checkpoint is kept");
        ++updates_;
        sum_critic_ += l.critic;
        sum_actor_ += l.actor;
        sum_alpha_loss_ += l.alpha_loss;
        sum_q_ += l.mean_q;
        ++loss_count_;
        last_alpha_ = std::exp(agent_.log_alpha);
      }
    }
    if (steps_ >= next_log_) {
      log_row();
      next_log_ += config_.log_every;
    }
    progress_line(false);
    const bool stopping = stop && stop();
    // The demonstrators' internal state (velocity filters) is not checkpointed: no checkpoint
    // before learning_starts then. That phase lasts seconds; a kill in it means starting again.
    if (!demos_.empty() && steps_ < config_.learning_starts && steps_ < config_.total_steps) {
      if (stopping) {
        std::fprintf(stderr, "\nstopped during the demonstration phase: no checkpoint written\n");
        break;
      }
      continue;
    }
    if (steps_ >= next_checkpoint_ || steps_ >= config_.total_steps || stopping) {
      wall_time_s_ += now_s() - session_start_;
      session_start_ = now_s();
      // Advanced before writing, so the checkpoint holds the next one: a run resumed from it
      // must not write a checkpoint again at its first step.
      while (next_checkpoint_ <= steps_) next_checkpoint_ += config_.checkpoint_every;
      write_checkpoint();
    }
    if (stopping) break;
  }
  progress_line(true);
  std::fprintf(stderr, "\n");
  if (filter_ && filter_->cycles() > 0)
    std::fprintf(
        stderr, "[%s] safety filter: acted on %.2f %% of %lld cycles\n", config_.name.c_str(),
        100.0 * static_cast<double>(filter_->acted()) / static_cast<double>(filter_->cycles()),
        filter_->cycles());
}

}  // namespace evade::sac
