// SacAgent: Soft Actor-Critic with Stable-Baselines3's semantics (Haarnoja et al. 2018, SB3 1.x).
//
//  * actor: obs -> hidden (ReLU) -> head [mu; log_std] (one fused 2*act layer), log_std clamped
//    to [-20, 2], action tanh(mu + exp(log_std) * eps), log-prob with the tanh correction
//    -sum log(1 - tanh(u)^2 + 1e-6);
//  * twin critics (obs, act) -> hidden (ReLU) -> 1, with Polyak-averaged targets;
//  * learned log entropy coefficient, target entropy -act_dim;
//  * update order: entropy step, critic step on min of the target critics, actor step on min of
//    the (just updated) critics, then Polyak. Unlike SB3, the actor step computes no critic weight
//    gradients (they are never used), which saves two GEMMs per critic layer.
//  * with a thread pool (set_pool), the two critics' passes run on two threads: they are
//    independent, so the result is the same bits as on one thread.
//  * with options.bf16_products every network's products take bf16 inputs (fp32 sums, fp32
//    master weights and Adam; bf16_matmul.hpp), about twice as fast where the CPU has native bf16.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/thread_pool.hpp"
#include "sac/adam.hpp"
#include "sac/mlp.hpp"

namespace evade::sac {

struct SacOptions {
  int obs_dim = 20;
  int act_dim = 6;
  std::vector<int> hidden = {512, 256};
  double gamma = 0.99;
  double tau = 0.005;
  double lr = 3e-4;
  double target_entropy = -6.0;
  double init_log_alpha = 0.0;  // SB3 "auto" starts the coefficient at 1
  double log_std_min = -20.0;
  double log_std_max = 2.0;
  double tanh_eps = 1e-6;
  // Upper bound on the discounted (reward-only) return; +inf = no clipping (SB3). The bootstrap
  // value min Q'(s', a') is clipped at the soft value's bound max_return + alpha act_dim ln(2) /
  // (1 - gamma): a tanh-squashed policy's entropy is at most the uniform distribution's.
  double max_return = std::numeric_limits<double>::infinity();
  // Every network's products with bf16 inputs and fp32 sums (bf16_matmul.hpp; float agents
  // only): weights, gradients and Adam stay fp32. false = Eigen's fp32 GEMMs.
  bool bf16_products = false;
};

// A training batch, one sample per column.
template <class S>
struct SacBatch {
  Mat<S> obs;       // [obs_dim x B]
  Mat<S> act;       // [act_dim x B], in [-1, 1]
  Mat<S> next_obs;  // [obs_dim x B]
  Vec<S> reward;    // [B]
  Vec<S> done;      // [B]: 1 = terminal (no bootstrap); time-limit ends are stored as 0
};

struct SacLosses {
  double critic = 0, actor = 0, alpha_loss = 0, alpha = 0;
  double mean_q = 0, mean_log_prob = 0;
  double bc = 0;  // behaviour-cloning loss on the demonstration batch (0 without one)
};

// Outputs of one actor pass (kept for the backward pass).
template <class S>
struct ActorPass {
  Mat<S> head;     // [2 act x B]: mu rows then raw log_std rows
  Mat<S> log_std;  // clamped
  Mat<S> std;
  Mat<S> eps;
  Mat<S> action;    // tanh(u)
  Vec<S> log_prob;  // [B]
};

template <class S>
class SacAgent {
 public:
  SacAgent() = default;
  SacAgent(const SacOptions& o, Rng& init_rng) : options(o), log_alpha(o.init_log_alpha) {
    std::vector<int> latent = {o.obs_dim};
    latent.insert(latent.end(), o.hidden.begin(), o.hidden.end());
    actor_latent = Mlp<S>(latent, /*relu_on_last=*/true);
    actor_head = Mlp<S>({o.hidden.back(), 2 * o.act_dim}, false);
    std::vector<int> critic = {o.obs_dim + o.act_dim};
    critic.insert(critic.end(), o.hidden.begin(), o.hidden.end());
    critic.push_back(1);
    q1 = Mlp<S>(critic, false);
    q2 = Mlp<S>(critic, false);
    // SB3 builds mu and log_std as two nn.Linear layers; initialising the fused head row block
    // by row block from one stream is the same distribution.
    actor_latent.init_pytorch_default(init_rng);
    actor_head.init_pytorch_default(init_rng);
    q1.init_pytorch_default(init_rng);
    q2.init_pytorch_default(init_rng);
    for (Mlp<S>* m : {&actor_latent, &actor_head, &q1, &q2}) m->set_bf16(o.bf16_products);
    q1_target = q1;  // copies get their own bf16 products
    q2_target = q2;
    AdamOptions a;
    a.lr = o.lr;
    latent_opt = Adam<S>(actor_latent, a);
    head_opt = Adam<S>(actor_head, a);
    q1_opt = Adam<S>(q1, a);
    q2_opt = Adam<S>(q2, a);
    alpha_opt.options = a;
  }

  // Runs the twin critics' work on the pool (nullptr or one thread: in turn on this thread).
  void set_pool(ThreadPool* pool) { pool_ = pool; }

  // Actor pass on obs with the given standard-normal noise (eps [act x B]).
  void actor_forward(const Mat<S>& obs, const Mat<S>& eps, ActorPass<S>* p) {
    const int A = options.act_dim;
    p->head = actor_head.forward(actor_latent.forward(obs));
    p->log_std =
        p->head.bottomRows(A).cwiseMax(S(options.log_std_min)).cwiseMin(S(options.log_std_max));
    p->std = p->log_std.array().exp();
    p->eps = eps;
    const Mat<S> u = p->head.topRows(A) + (p->std.array() * eps.array()).matrix();
    p->action = u.array().tanh();
    const S half_log_2pi = S(0.5 * std::log(2.0 * 3.14159265358979323846));
    const Mat<S> normal = -S(0.5) * eps.array().square() - p->log_std.array() - half_log_2pi;
    const Mat<S> correction = (S(1) - p->action.array().square() + S(options.tanh_eps)).log();
    p->log_prob = (normal - correction).colwise().sum().transpose();
  }

  // Deterministic action tanh(mu) for obs [obs x B].
  Mat<S> deterministic_action(const Mat<S>& obs) {
    const Mat<S> head = actor_head.forward(actor_latent.forward(obs));
    return head.topRows(options.act_dim).array().tanh();
  }

  // One SAC gradient step. eps_pi and eps_next are the reparameterisation noise for the
  // current and next observations ([act x B], standard normal). train_actor = false runs only
  // the critic step and Polyak (critic warm-up on demonstrations: the actor and the entropy
  // coefficient stay as they are).
  //
  // With demo (observations and actions of demonstrations) and bc_weight > 0, the actor loss
  // gains a behaviour-cloning term, bc_weight * mean|Q| * (the bc_update loss on demo), as in
  // TD3+BC (Fujimoto & Gu 2021): normalised by the batch's mean |Q| (not differentiated), it
  // keeps the same weight against the critic's gradient whatever the reward scale. It holds a
  // policy started from demonstrations near them while the critics are still wrong elsewhere.
  SacLosses update(const SacBatch<S>& b, const Mat<S>& eps_pi, const Mat<S>& eps_next,
                   bool train_actor = true, const SacBatch<S>* demo = nullptr,
                   double bc_weight = 0.0) {
    const int A = options.act_dim, D = options.obs_dim;
    const Eigen::Index B = b.obs.cols();
    const S inv_b = S(1) / S(B);
    const bool with_bc = train_actor && demo != nullptr && bc_weight > 0;
    const Eigen::Index Bd = with_bc ? demo->obs.cols() : 0;
    SacLosses out;

    // Next actions first (no gradients needed); the actor is unchanged until its own step, so
    // this equals SB3's order while keeping the current-observation pass cached for backward.
    ActorPass<S> next;
    actor_forward(b.next_obs, eps_next, &next);
    ActorPass<S>& pi = pi_;
    if (with_bc) {
      // One actor pass over [batch | demonstrations]; only the first B columns are sampled.
      obs_cat_.resize(D, B + Bd);
      obs_cat_.leftCols(B) = b.obs;
      obs_cat_.rightCols(Bd) = demo->obs;
      eps_cat_ = Mat<S>::Zero(A, B + Bd);
      eps_cat_.leftCols(B) = eps_pi;
      actor_forward(obs_cat_, eps_cat_, &pi);
    } else {
      actor_forward(b.obs, eps_pi, &pi);
    }

    // Entropy coefficient: loss -(log_alpha * (log_prob + target_entropy)).mean().
    const double alpha = std::exp(log_alpha);
    const double mean_logp = static_cast<double>(pi.log_prob.head(B).mean());
    out.alpha_loss = -log_alpha * (mean_logp + options.target_entropy);
    if (train_actor) alpha_opt.step(&log_alpha, -(mean_logp + options.target_entropy));
    out.alpha = alpha;
    out.mean_log_prob = mean_logp;

    // Target: r + (1 - done) * gamma * (min target Q(s', a') - alpha * log pi(a'|s')).
    x_next_.resize(D + A, B);
    x_next_.topRows(D) = b.next_obs;
    x_next_.bottomRows(A) = next.action;
    Mat<S> tq[2];
    for_each_critic([&](int i) { tq[i] = target_critic(i).forward(x_next_); });
    const double max_soft_value =
        options.gamma < 1.0 ? options.max_return + alpha * A * std::log(2.0) / (1.0 - options.gamma)
                            : std::numeric_limits<double>::infinity();
    const Vec<S> next_q = tq[0].cwiseMin(tq[1]).transpose();
    const Vec<S> next_v =
        next_q.cwiseMin(static_cast<S>(max_soft_value)) - S(alpha) * next.log_prob;
    const Vec<S> y =
        b.reward +
        (S(options.gamma) * (Vec<S>::Ones(B) - b.done).array() * next_v.array()).matrix();

    // Critic step: 0.5 * sum_i mean((Q_i - y)^2).
    x_data_.resize(D + A, B);
    x_data_.topRows(D) = b.obs;
    x_data_.bottomRows(A) = b.act;
    Mat<S> cq[2];
    for_each_critic([&](int i) {
      cq[i] = critic(i).forward(x_data_);
      critic(i).backward((cq[i] - y.transpose()) * inv_b, true, nullptr);
      critic_opt(i).step(&critic(i));
    });
    out.critic = 0.5 * static_cast<double>(((cq[0] - y.transpose()).array().square().mean() +
                                            (cq[1] - y.transpose()).array().square().mean()));
    out.mean_q = static_cast<double>(cq[0].mean());
    if (!train_actor) {
      for_each_critic([&](int i) { polyak_update(critic(i), &target_critic(i), S(options.tau)); });
      return out;
    }

    // Actor step: mean(alpha * log pi - min_i Q_i(s, a_pi)), through the updated critics.
    x_pi_.resize(D + A, B);
    x_pi_.topRows(D) = b.obs;
    x_pi_.bottomRows(A) = pi.action.leftCols(B);
    // Each critic keeps its own forward cache, so both can be evaluated before either backward.
    Mat<S> pq[2];
    for_each_critic([&](int i) { pq[i] = critic(i).forward(x_pi_); });
    const Mat<S>& p1 = pq[0];
    const Mat<S>& p2 = pq[1];
    Mat<S> g1 = Mat<S>::Zero(1, B), g2 = Mat<S>::Zero(1, B);
    double actor_loss = 0;
    for (Eigen::Index k = 0; k < B; ++k) {
      const bool first = p1(0, k) <= p2(0, k);  // torch.min picks the first on ties
      (first ? g1 : g2)(0, k) = -inv_b;
      actor_loss += alpha * static_cast<double>(pi.log_prob[k]) -
                    static_cast<double>(first ? p1(0, k) : p2(0, k));
    }
    out.actor = actor_loss / static_cast<double>(B);
    Mat<S> dx[2];
    for_each_critic([&](int i) { critic(i).backward(i == 0 ? g1 : g2, false, &dx[i]); });
    const Mat<S> da = dx[0].bottomRows(A) + dx[1].bottomRows(A);

    const Mat<S> act_pi = pi.action.leftCols(B);
    const Mat<S> one_minus_a2 = (S(1) - act_pi.array().square()).matrix();
    const Mat<S> g = (S(2) * act_pi.array() * one_minus_a2.array() /
                      (one_minus_a2.array() + S(options.tanh_eps)));
    const S alpha_b = S(alpha) * inv_b;
    const Mat<S> du = (da.array() * one_minus_a2.array() + alpha_b * g.array()).matrix();
    Mat<S> dhead(2 * A, B + Bd);
    dhead.topLeftCorner(A, B) = du;
    const Mat<S> raw = pi.head.bottomRows(A);
    for (Eigen::Index k = 0; k < B; ++k) {
      for (int j = 0; j < A; ++j) {
        const bool clamped =
            raw(j, k) < S(options.log_std_min) || raw(j, k) > S(options.log_std_max);
        dhead(A + j, k) = clamped ? S(0) : du(j, k) * pi.std(j, k) * pi.eps(j, k) - alpha_b;
      }
    }
    if (with_bc) {
      double mean_abs_q = 0;
      for (Eigen::Index k = 0; k < B; ++k)
        mean_abs_q += std::fabs(static_cast<double>(std::min(p1(0, k), p2(0, k))));
      mean_abs_q /= static_cast<double>(B);
      const double lambda = bc_weight * mean_abs_q;
      Mat<S> dbc(2 * A, Bd);
      out.bc = bc_gradient(pi.head.rightCols(Bd), demo->act, &dbc);
      dhead.rightCols(Bd) = dbc * S(lambda);
      out.actor += lambda * out.bc;
    }
    // The actor's caches still hold the pass on b.obs (the critics never touch them).
    Mat<S> dlatent;
    actor_head.backward(dhead, true, &dlatent);
    actor_latent.backward(dlatent, true, nullptr);
    latent_opt.step(&actor_latent);
    head_opt.step(&actor_head);

    for_each_critic([&](int i) { polyak_update(critic(i), &target_critic(i), S(options.tau)); });
    return out;
  }

  // One behaviour-cloning step on demonstrations act [act x B] (in [-1, 1]): see bc_gradient.
  // Returns the loss.
  double bc_update(const Mat<S>& obs, const Mat<S>& act) {
    const Mat<S> head = actor_head.forward(actor_latent.forward(obs));
    Mat<S> dhead(2 * options.act_dim, obs.cols());
    const double loss = bc_gradient(head, act, &dhead);
    Mat<S> dlatent;
    actor_head.backward(dhead, true, &dlatent);
    actor_latent.backward(dlatent, true, nullptr);
    latent_opt.step(&actor_latent);
    head_opt.step(&actor_head);
    return loss;
  }

  // Behaviour-cloning loss of actor heads [mu; raw log_std] on demonstrated actions: the
  // negative log-likelihood of u = atanh(a) under N(mu, sigma), mean over samples of
  // sum_j [(u - mu)^2 / (2 sigma^2) + log sigma] (the tanh correction does not depend on the
  // network, so it is left out), and its gradient with respect to the heads. Actions are
  // clipped to +-kBcActionClip: saturated demonstrations would ask for an infinite mean.
  double bc_gradient(const Mat<S>& head, const Mat<S>& act, Mat<S>* dhead) const {
    const int A = options.act_dim;
    const Eigen::Index B = head.cols();
    const S inv_b = S(1) / S(B);
    double loss = 0;
    for (Eigen::Index k = 0; k < B; ++k) {
      for (int j = 0; j < A; ++j) {
        const S a = std::min(std::max(act(j, k), S(-kBcActionClip)), S(kBcActionClip));
        const S u = S(0.5) * std::log((S(1) + a) / (S(1) - a));
        const S raw = head(A + j, k);
        const bool clamped = raw < S(options.log_std_min) || raw > S(options.log_std_max);
        const S log_std = std::min(std::max(raw, S(options.log_std_min)), S(options.log_std_max));
        const S inv_var = std::exp(S(-2) * log_std);
        const S err = u - head(j, k);
        loss += static_cast<double>(S(0.5) * err * err * inv_var + log_std);
        (*dhead)(j, k) = -err * inv_var * inv_b;
        (*dhead)(A + j, k) = clamped ? S(0) : (S(1) - err * err * inv_var) * inv_b;
      }
    }
    return loss / static_cast<double>(B);
  }

  static constexpr double kBcActionClip = 0.995;  // atanh(0.995) = 3.0

  SacOptions options;
  Mlp<S> actor_latent, actor_head, q1, q2, q1_target, q2_target;
  double log_alpha = 0.0;
  Adam<S> latent_opt, head_opt, q1_opt, q2_opt;
  ScalarAdam alpha_opt;

 private:
  Mlp<S>& critic(int i) { return i == 0 ? q1 : q2; }
  Mlp<S>& target_critic(int i) { return i == 0 ? q1_target : q2_target; }
  Adam<S>& critic_opt(int i) { return i == 0 ? q1_opt : q2_opt; }
  // fn(0) and fn(1), one per critic: on two threads when the pool has them.
  template <class F>
  void for_each_critic(const F& fn) {
    if (pool_ != nullptr && pool_->size() > 1) {
      pool_->parallel_for(2, [&](int i, int) { fn(i); });
    } else {
      fn(0);
      fn(1);
    }
  }

  ThreadPool* pool_ = nullptr;
  ActorPass<S> pi_;
  Mat<S> x_next_, x_data_, x_pi_, obs_cat_, eps_cat_;
};

}  // namespace evade::sac
