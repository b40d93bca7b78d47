// SAC building blocks against independent computations (double precision): MLP gradients vs
// central differences, Adam vs the formula, the tanh-Gaussian log-prob, and one full SAC update
// whose gradients are checked against finite differences of losses written out in this test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <utility>
#include <vector>

#include "sac/adam.hpp"
#include "sac/mlp.hpp"
#include "sac/sac_agent.hpp"

namespace {

using namespace evade;
using namespace evade::sac;
using MatD = Mat<double>;
using VecD = Vec<double>;

MatD random_matrix(int r, int c, Rng& rng, double scale = 1.0) {
  MatD m(r, c);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = scale * rng.normal();
  return m;
}

// max_i |a[i] - b[i]| of two gradients of equal size (callers assert the sizes first).
double max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i)
    worst = std::fmax(worst, std::fabs(a[i] - b[i]));
  return worst;
}

// Options of a small agent for the written-out checks (SacOptions' other defaults kept).
SacOptions small_options(int obs_dim, int act_dim, std::vector<int> hidden) {
  SacOptions o;
  o.obs_dim = obs_dim;
  o.act_dim = act_dim;
  o.hidden = std::move(hidden);
  return o;
}

// Visits every parameter of the network (weights, then biases, layer by layer).
void for_each_param(Mlp<double>& net, const std::function<void(double&, double grad)>& fn) {
  for (Linear<double>& l : net.layers) {
    for (Eigen::Index k = 0; k < l.W.size(); ++k) fn(l.W.data()[k], l.gW.data()[k]);
    for (Eigen::Index k = 0; k < l.b.size(); ++k) fn(l.b.data()[k], l.gb.data()[k]);
  }
}

// Central differences of loss() with respect to every parameter of net (same visiting order as
// for_each_param), and the gradients the network stored in its last backward pass.
std::vector<double> numeric_gradient(Mlp<double>& net, const std::function<double()>& loss,
                                     double h = 1e-6) {
  std::vector<double> g;
  for_each_param(net, [&](double& p, double) {
    const double keep = p;
    p = keep + h;
    const double lp = loss();
    p = keep - h;
    const double lm = loss();
    p = keep;
    g.push_back((lp - lm) / (2 * h));
  });
  return g;
}

std::vector<double> stored_gradient(Mlp<double> net) {
  std::vector<double> g;
  for_each_param(net, [&](double&, double grad) { g.push_back(grad); });
  return g;
}

TEST(Mlp, BackwardMatchesCentralDifferences) {
  Rng rng(3);
  Mlp<double> net({5, 7, 6, 3}, false);
  net.init_pytorch_default(rng);
  const MatD X = random_matrix(5, 4, rng);
  const MatD C = random_matrix(3, 4, rng);  // loss = sum(C .* f(X))
  auto loss = [&] { return (C.array() * net.forward(X).array()).sum(); };
  loss();
  MatD dX;
  net.backward(C, true, &dX);
  const std::vector<double> analytic = stored_gradient(net), numeric = numeric_gradient(net, loss);
  ASSERT_EQ(numeric.size(), analytic.size());
  EXPECT_LT(max_abs_difference(numeric, analytic), 1e-7);
  const double h = 1e-6;
  MatD Xp = X;
  for (Eigen::Index k = 0; k < X.size(); ++k) {
    Xp.data()[k] = X.data()[k] + h;
    const double lp = (C.array() * net.forward(Xp).array()).sum();
    Xp.data()[k] = X.data()[k] - h;
    const double lm = (C.array() * net.forward(Xp).array()).sum();
    Xp.data()[k] = X.data()[k];
    EXPECT_NEAR((lp - lm) / (2 * h), dX.data()[k], 1e-7);
  }
}

TEST(Adam, TwoStepsMatchTheFormula) {
  Mlp<double> net({1, 1}, false);
  net.layers[0].W(0, 0) = 0.5;
  net.layers[0].b(0) = -0.25;
  AdamOptions o;
  o.lr = 0.1;
  Adam<double> adam(net, o);
  const double g[2] = {0.3, -0.7};
  double p = 0.5, m = 0, v = 0;
  for (int t = 1; t <= 2; ++t) {
    net.layers[0].gW(0, 0) = g[t - 1];
    net.layers[0].gb(0) = 0.0;
    adam.step(&net);
    m = 0.9 * m + 0.1 * g[t - 1];
    v = 0.999 * v + 0.001 * g[t - 1] * g[t - 1];
    const double mhat = m / (1 - std::pow(0.9, t)), vhat = v / (1 - std::pow(0.999, t));
    p -= 0.1 * mhat / (std::sqrt(vhat) + 1e-8);
    EXPECT_NEAR(net.layers[0].W(0, 0), p, 1e-14);
  }
  EXPECT_DOUBLE_EQ(net.layers[0].b(0), -0.25);  // zero gradient: no move
}

TEST(SacActor, LogProbMatchesChangeOfVariables) {
  Rng rng(11);
  SacOptions o = small_options(4, 3, {8});
  SacAgent<double> agent(o, rng);
  const MatD obs = random_matrix(4, 6, rng);
  const MatD eps = random_matrix(3, 6, rng);
  ActorPass<double> p;
  agent.actor_forward(obs, eps, &p);
  const double kPi = 3.14159265358979323846;
  for (int k = 0; k < 6; ++k) {
    double direct = 0;
    for (int j = 0; j < 3; ++j) {
      const double mu = p.head(j, k), ls = std::clamp(p.head(3 + j, k), -20.0, 2.0),
                   sd = std::exp(ls);
      const double u = mu + sd * eps(j, k);
      EXPECT_NEAR(p.action(j, k), std::tanh(u), 1e-15);
      // log N(u; mu, sd) - log(1 - tanh(u)^2 + 1e-6)
      direct += -0.5 * ((u - mu) / sd) * ((u - mu) / sd) - std::log(sd) - 0.5 * std::log(2 * kPi) -
                std::log(1 - std::tanh(u) * std::tanh(u) + 1e-6);
    }
    EXPECT_NEAR(p.log_prob[k], direct, 1e-12);
  }
}

// Independent forward of a ReLU MLP with a scalar loop (no Eigen products).
double mlp_scalar(const Mlp<double>& net, const std::vector<double>& x,
                  std::vector<double>* out_vec = nullptr) {
  std::vector<double> a = x;
  for (size_t i = 0; i < net.layers.size(); ++i) {
    const Linear<double>& l = net.layers[i];
    std::vector<double> z(l.W.rows());
    for (int r = 0; r < l.W.rows(); ++r) {
      double s = l.b[r];
      for (int c = 0; c < l.W.cols(); ++c) s += l.W(r, c) * a[c];
      z[r] = s;
    }
    if (i + 1 < net.layers.size()) {
      for (double& v : z) v = std::fmax(v, 0.0);
    }
    a = z;
  }
  if (out_vec) *out_vec = a;
  return a[0];
}

struct Sample {
  std::vector<double> obs, act, next_obs, eps_pi, eps_next;
  double reward, done;
};

// A batch of B random samples (3 observations, 2 actions; sample 2 terminal), kept both as
// columns for the agent and per sample for the written-out losses.
void random_batch(int B, Rng& rng, std::vector<Sample>* samples, SacBatch<double>* batch,
                  MatD* eps_pi, MatD* eps_next) {
  samples->assign(B, Sample{});
  batch->obs.resize(3, B);
  batch->act.resize(2, B);
  batch->next_obs.resize(3, B);
  batch->reward.resize(B);
  batch->done.resize(B);
  eps_pi->resize(2, B);
  eps_next->resize(2, B);
  for (int k = 0; k < B; ++k) {
    Sample& s = (*samples)[k];
    for (int i = 0; i < 3; ++i) {
      s.obs.push_back(rng.normal());
      s.next_obs.push_back(rng.normal());
      batch->obs(i, k) = s.obs[i];
      batch->next_obs(i, k) = s.next_obs[i];
    }
    for (int j = 0; j < 2; ++j) {
      s.act.push_back(rng.uniform(-1, 1));
      s.eps_pi.push_back(rng.normal());
      s.eps_next.push_back(rng.normal());
      batch->act(j, k) = s.act[j];
      (*eps_pi)(j, k) = s.eps_pi[j];
      (*eps_next)(j, k) = s.eps_next[j];
    }
    s.reward = rng.normal();
    s.done = k == 2 ? 1.0 : 0.0;
    batch->reward[k] = s.reward;
    batch->done[k] = s.done;
  }
}

// Actor head [mu; raw log_std] for one observation, written out with scalar loops.
std::vector<double> head_scalar(const SacAgent<double>& ag, const std::vector<double>& obs) {
  std::vector<double> a = obs;
  for (const Linear<double>& l : ag.actor_latent.layers) {
    std::vector<double> z(l.W.rows());
    for (int r = 0; r < l.W.rows(); ++r) {
      double s = l.b[r];
      for (int c = 0; c < l.W.cols(); ++c) s += l.W(r, c) * a[c];
      z[r] = std::fmax(s, 0.0);
    }
    a = z;
  }
  std::vector<double> head;
  mlp_scalar(ag.actor_head, a, &head);
  return head;
}

// The cloning loss written out per sample: negative log-likelihood of atanh(clip(a, 0.995))
// under N(mu, sigma) of the actor's head, sigma from the clamped log-std, mean over samples.
double cloning_nll(const SacAgent<double>& ag, const MatD& obs, const MatD& act) {
  double sum = 0;
  for (Eigen::Index k = 0; k < obs.cols(); ++k) {
    const MatD column = obs.col(k);
    const std::vector<double> head =
        head_scalar(ag, std::vector<double>(column.data(), column.data() + column.size()));
    const int A = ag.options.act_dim;
    for (int j = 0; j < A; ++j) {
      const double u = std::atanh(std::clamp(act(j, k), -0.995, 0.995));
      const double ls = std::clamp(head[A + j], -20.0, 2.0);
      sum += 0.5 * (u - head[j]) * (u - head[j]) / std::exp(2 * ls) + ls;
    }
  }
  return sum / static_cast<double>(obs.cols());
}

// Central differences of loss(agent) at `at`'s actor parameters, latent layers then head: the
// order actor_stored_gradient uses.
std::vector<double> actor_numeric_gradient(
    const SacAgent<double>& at, const std::function<double(const SacAgent<double>&)>& loss) {
  SacAgent<double> probe = at;
  auto probe_loss = [&] { return loss(probe); };
  std::vector<double> g = numeric_gradient(probe.actor_latent, probe_loss);
  const std::vector<double> head = numeric_gradient(probe.actor_head, probe_loss);
  g.insert(g.end(), head.begin(), head.end());
  return g;
}

// The same for the cloning loss on (obs, act).
std::vector<double> cloning_numeric_gradient(const SacAgent<double>& at, const MatD& obs,
                                             const MatD& act) {
  return actor_numeric_gradient(
      at, [&](const SacAgent<double>& agent) { return cloning_nll(agent, obs, act); });
}

// The actor gradients an agent stored in its last step (latent layers, then head).
std::vector<double> actor_stored_gradient(const SacAgent<double>& agent) {
  std::vector<double> g = stored_gradient(agent.actor_latent);
  const std::vector<double> head = stored_gradient(agent.actor_head);
  g.insert(g.end(), head.begin(), head.end());
  return g;
}

// Squashed Gaussian written out for one sample: returns action and log-prob.
void actor_scalar(const SacAgent<double>& ag, const std::vector<double>& obs,
                  const std::vector<double>& eps, std::vector<double>* action, double* logp) {
  const std::vector<double> head = head_scalar(ag, obs);
  const int A = ag.options.act_dim;
  action->resize(A);
  *logp = 0;
  for (int j = 0; j < A; ++j) {
    const double ls = std::clamp(head[A + j], -20.0, 2.0);
    const double u = head[j] + std::exp(ls) * eps[j];
    (*action)[j] = std::tanh(u);
    *logp += -0.5 * eps[j] * eps[j] - ls - 0.5 * std::log(2 * 3.14159265358979323846) -
             std::log(1 - std::tanh(u) * std::tanh(u) + 1e-6);
  }
}

std::vector<double> cat(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r = a;
  r.insert(r.end(), b.begin(), b.end());
  return r;
}

// SAC's critic loss written out per sample: targets from `before`'s target critics and actor
// (its entropy coefficient alpha), the bootstrap value clipped at `bound`, critics c1 and c2.
double critic_loss(const SacAgent<double>& before, const std::vector<Sample>& samples,
                   const Mlp<double>& c1, const Mlp<double>& c2, double alpha,
                   double bound = INFINITY) {
  double l = 0;
  for (const Sample& s : samples) {
    std::vector<double> na;
    double nlogp;
    actor_scalar(before, s.next_obs, s.eps_next, &na, &nlogp);
    const double tq = std::fmin(mlp_scalar(before.q1_target, cat(s.next_obs, na)),
                                mlp_scalar(before.q2_target, cat(s.next_obs, na)));
    const double y = s.reward + (1 - s.done) * 0.99 * (std::fmin(tq, bound) - alpha * nlogp);
    const double e1 = mlp_scalar(c1, cat(s.obs, s.act)) - y,
                 e2 = mlp_scalar(c2, cat(s.obs, s.act)) - y;
    l += e1 * e1 + e2 * e2;
  }
  return 0.5 * l / static_cast<double>(samples.size());
}

TEST(SacBehaviourCloning, LossAndGradientMatchTheGaussianLikelihood) {
  Rng rng(31);
  SacOptions o = small_options(3, 2, {6, 5});
  SacAgent<double> agent(o, rng);
  const SacAgent<double> before = agent;
  const int B = 4;
  const MatD obs = random_matrix(3, B, rng);
  MatD act(2, B);
  for (Eigen::Index k = 0; k < act.size(); ++k) act.data()[k] = rng.uniform(-0.9, 0.9);
  act(0, 1) = 1.0;  // saturated demonstration: clipped to 0.995 before atanh
  const double loss = agent.bc_update(obs, act);

  EXPECT_NEAR(loss, cloning_nll(before, obs, act), 1e-12);
  const std::vector<double> numeric = cloning_numeric_gradient(before, obs, act);
  const std::vector<double> analytic = actor_stored_gradient(agent);
  ASSERT_EQ(numeric.size(), analytic.size());
  EXPECT_LT(max_abs_difference(numeric, analytic), 1e-7);
  EXPECT_NE(agent.actor_head.layers[0].W, before.actor_head.layers[0].W);
  // Critics and the entropy coefficient are not touched.
  EXPECT_EQ(agent.q1.layers[0].W, before.q1.layers[0].W);
  EXPECT_EQ(agent.log_alpha, before.log_alpha);

  // Repeated on the same data, the likelihood rises and the deterministic action moves toward
  // the demonstrations. (Not all the way: the Gaussian likelihood may rather widen sigma on a
  // sample than fit its mean, the known pitfall of this loss; see docs/sac.md.)
  auto mean_error = [&](SacAgent<double>& ag) {
    return (ag.deterministic_action(obs) - act.cwiseMin(0.995)).cwiseAbs().mean();
  };
  const double error_before = mean_error(agent), loss_before = agent.bc_update(obs, act);
  double loss_after = 0;
  for (int it = 0; it < 3000; ++it) loss_after = agent.bc_update(obs, act);
  const double error_after = mean_error(agent);
  std::printf("cloning 3000 steps: loss %.3f -> %.3f, mean |a - demo| %.3f -> %.3f\n", loss_before,
              loss_after, error_before, error_after);
  EXPECT_LT(loss_after, loss_before - 3.0);
  EXPECT_LT(error_after, 0.7 * error_before);
}

TEST(SacUpdate, CriticOnlyStepLeavesActorAndEntropyAlone) {
  Rng rng(41);
  SacOptions o = small_options(3, 2, {6});
  SacAgent<double> agent(o, rng);
  const SacAgent<double> before = agent;
  SacBatch<double> b;
  b.obs = random_matrix(3, 4, rng);
  b.next_obs = random_matrix(3, 4, rng);
  b.act = random_matrix(2, 4, rng, 0.5);
  b.reward = VecD::Ones(4);
  b.done = VecD::Zero(4);
  const MatD eps_pi = random_matrix(2, 4, rng), eps_next = random_matrix(2, 4, rng);
  SacAgent<double> full = before;
  const SacLosses lf = full.update(b, eps_pi, eps_next);
  const SacLosses lc = agent.update(b, eps_pi, eps_next, /*train_actor=*/false);
  EXPECT_EQ(lc.critic, lf.critic);
  EXPECT_EQ(agent.q1.layers[0].W, full.q1.layers[0].W);  // same critic step as the full update
  EXPECT_EQ(agent.q2_target.layers[0].W, full.q2_target.layers[0].W);
  EXPECT_NE(agent.q1.layers[0].W, before.q1.layers[0].W);
  EXPECT_EQ(agent.actor_latent.layers[0].W, before.actor_latent.layers[0].W);
  EXPECT_EQ(agent.actor_head.layers[0].W, before.actor_head.layers[0].W);
  EXPECT_EQ(agent.log_alpha, before.log_alpha);
  EXPECT_NE(full.log_alpha, before.log_alpha);
}

// The TD3+BC-style term: with demonstrations, the actor's gradient gains exactly
// bc_weight * mean|min Q| times the gradient of the cloning loss on them.
TEST(SacUpdate, CloningTermAddsItsScaledGradientToTheActor) {
  Rng rng(51);
  SacOptions o = small_options(3, 2, {6, 5});
  const SacAgent<double> before(o, rng);
  SacBatch<double> b, demo;
  b.obs = random_matrix(3, 4, rng);
  b.next_obs = random_matrix(3, 4, rng);
  b.act = random_matrix(2, 4, rng, 0.5);
  b.reward = random_matrix(4, 1, rng);
  b.done = VecD::Zero(4);
  demo.obs = random_matrix(3, 3, rng);
  demo.act = random_matrix(2, 3, rng, 0.5);
  const MatD eps_pi = random_matrix(2, 4, rng), eps_next = random_matrix(2, 4, rng);
  SacAgent<double> plain = before, cloned = before;
  const double w = 0.7;
  plain.update(b, eps_pi, eps_next);
  const SacLosses l = cloned.update(b, eps_pi, eps_next, true, &demo, w);

  double mean_abs_q = 0;  // through the updated critics, at the sampled actions
  for (int k = 0; k < 4; ++k) {
    const std::vector<double> s = {b.obs(0, k), b.obs(1, k), b.obs(2, k)};
    std::vector<double> act;
    double logp;
    actor_scalar(before, s, {eps_pi(0, k), eps_pi(1, k)}, &act, &logp);
    mean_abs_q +=
        std::fabs(std::fmin(mlp_scalar(plain.q1, cat(s, act)), mlp_scalar(plain.q2, cat(s, act))));
  }
  const double lambda = w * mean_abs_q / 4;
  EXPECT_NEAR(l.bc, cloning_nll(before, demo.obs, demo.act), 1e-12);
  const std::vector<double> numeric = cloning_numeric_gradient(before, demo.obs, demo.act);
  const std::vector<double> with = actor_stored_gradient(cloned),
                            without = actor_stored_gradient(plain);
  ASSERT_EQ(numeric.size(), with.size());
  double worst = 0;
  for (size_t i = 0; i < numeric.size(); ++i)
    worst = std::fmax(worst, std::fabs(with[i] - without[i] - lambda * numeric[i]));
  EXPECT_LT(worst, 1e-7);
  EXPECT_EQ(cloned.q1.layers[0].W, plain.q1.layers[0].W);  // the critic step is unchanged
}

TEST(SacUpdate, BootstrapValueIsClippedAtTheSoftReturnBound) {
  Rng rng(23);
  SacOptions o = small_options(3, 2, {6});
  o.init_log_alpha = std::log(0.3);
  SacAgent<double> loose(o, rng);
  // Target critics that over-estimate by far, as in a diverging run.
  loose.q1_target.layers.back().b[0] += 60.0;
  loose.q2_target.layers.back().b[0] += 60.0;
  SacAgent<double> clipped = loose;
  clipped.options.max_return = 1.0;
  const double cap = 1.0 + 0.3 * 2 * std::log(2.0) / (1 - 0.99);  // 42.6 < 60
  const SacAgent<double> before = loose;

  std::vector<Sample> samples;
  SacBatch<double> batch;
  MatD eps_pi, eps_next;
  random_batch(5, rng, &samples, &batch, &eps_pi, &eps_next);
  const double loss_loose = loose.update(batch, eps_pi, eps_next).critic;
  const double loss_clipped = clipped.update(batch, eps_pi, eps_next).critic;
  EXPECT_NEAR(loss_loose, critic_loss(before, samples, before.q1, before.q2, 0.3), 1e-9);
  EXPECT_NEAR(loss_clipped, critic_loss(before, samples, before.q1, before.q2, 0.3, cap), 1e-9);
  EXPECT_GT(loss_loose, loss_clipped + 100.0);  // the bound did bite
}

// Visits every parameter of the network without a gradient (targets keep none).
void for_each_value(const Mlp<double>& net, const std::function<void(double)>& fn) {
  for (const Linear<double>& l : net.layers) {
    for (Eigen::Index k = 0; k < l.W.size(); ++k) fn(l.W.data()[k]);
    for (Eigen::Index k = 0; k < l.b.size(); ++k) fn(l.b.data()[k]);
  }
}

std::vector<double> values(const Mlp<double>& net) {
  std::vector<double> v;
  for_each_value(net, [&](double p) { v.push_back(p); });
  return v;
}

// One PyTorch Adam step (lr 3e-4, betas 0.9/0.999, eps 1e-8, first step) on every parameter of
// `before` with the gradients `grad`, written out here.
std::vector<double> adam_first_step(const Mlp<double>& before, const std::vector<double>& grad) {
  std::vector<double> p = values(before);
  for (size_t i = 0; i < p.size(); ++i) {
    const double m = 0.1 * grad[i], v = 0.001 * grad[i] * grad[i];
    p[i] -= 3e-4 * (m / 0.1) / (std::sqrt(v / 0.001) + 1e-8);
  }
  return p;
}

TEST(SacUpdate, GradientsAndStepsMatchIndependentComputation) {
  Rng rng(21);
  SacOptions o = small_options(3, 2, {6, 5});
  o.target_entropy = -2;
  o.init_log_alpha = std::log(0.3);
  SacAgent<double> agent(o, rng);
  // Make the targets differ from the critics, as after some training.
  for_each_param(agent.q1_target, [&](double& p, double) { p += 0.05 * rng.normal(); });
  for_each_param(agent.q2_target, [&](double& p, double) { p += 0.05 * rng.normal(); });
  // A mid-run entropy optimiser: past Adam's first step the move depends on the gradient's
  // size, not only its sign.
  agent.alpha_opt.t = 3;
  agent.alpha_opt.m = 0.04;
  agent.alpha_opt.v = 0.003;
  const SacAgent<double> before = agent;

  const int B = 5;
  std::vector<Sample> samples;
  SacBatch<double> batch;
  MatD eps_pi, eps_next;
  random_batch(B, rng, &samples, &batch, &eps_pi, &eps_next);
  const SacLosses losses = agent.update(batch, eps_pi, eps_next);

  const double alpha = 0.3;
  auto critic_loss_of = [&](const Mlp<double>& c1, const Mlp<double>& c2) {
    return critic_loss(before, samples, c1, c2, alpha);
  };
  EXPECT_NEAR(losses.critic, critic_loss_of(before.q1, before.q2), 1e-12);

  // Both critics' stored gradients, parameter by parameter (same visiting order), and the Adam
  // step each took with them.
  Mlp<double> c1 = before.q1, c2 = before.q2;
  const std::vector<double> numeric_q1 =
      numeric_gradient(c1, [&] { return critic_loss_of(c1, c2); });
  const std::vector<double> numeric_q2 =
      numeric_gradient(c2, [&] { return critic_loss_of(c1, c2); });
  const std::vector<double> stored_q1 = stored_gradient(agent.q1),
                            stored_q2 = stored_gradient(agent.q2);
  ASSERT_EQ(numeric_q1.size(), stored_q1.size());
  ASSERT_EQ(numeric_q2.size(), stored_q2.size());
  EXPECT_LT(max_abs_difference(numeric_q1, stored_q1), 1e-7) << "q1 gradient";
  EXPECT_LT(max_abs_difference(numeric_q2, stored_q2), 1e-7) << "q2 gradient";
  EXPECT_LT(max_abs_difference(values(agent.q1), adam_first_step(before.q1, stored_q1)), 1e-15);
  EXPECT_LT(max_abs_difference(values(agent.q2), adam_first_step(before.q2, stored_q2)), 1e-15);

  // Actor loss with the *updated* critics and the pre-update alpha.
  auto actor_loss = [&](const SacAgent<double>& a) {
    double l = 0;
    for (const Sample& s : samples) {
      std::vector<double> act;
      double logp;
      actor_scalar(a, s.obs, s.eps_pi, &act, &logp);
      const double q =
          std::fmin(mlp_scalar(agent.q1, cat(s.obs, act)), mlp_scalar(agent.q2, cat(s.obs, act)));
      l += alpha * logp - q;
    }
    return l / B;
  };
  EXPECT_NEAR(losses.actor, actor_loss(before), 1e-12);
  const std::vector<double> numeric = actor_numeric_gradient(before, actor_loss);
  const std::vector<double> analytic = actor_stored_gradient(agent);
  ASSERT_EQ(numeric.size(), analytic.size());
  EXPECT_LT(max_abs_difference(numeric, analytic), 1e-6) << "actor gradient";

  // Entropy coefficient: the loss -log_alpha (mean log pi + target entropy) written out, its
  // central difference in log_alpha, the gradient the optimiser stored in its first moment
  // (m = 0.9 m0 + 0.1 g), and the step Adam took with it.
  auto alpha_loss = [&](double log_a) {
    double mean_logp = 0;
    for (const Sample& s : samples) {
      std::vector<double> act;
      double logp;
      actor_scalar(before, s.obs, s.eps_pi, &act, &logp);
      mean_logp += logp / B;
    }
    return -log_a * (mean_logp + o.target_entropy);
  };
  const double la0 = before.log_alpha, h = 1e-6;
  const double g_alpha = (alpha_loss(la0 + h) - alpha_loss(la0 - h)) / (2 * h);
  EXPECT_NEAR(losses.alpha_loss, alpha_loss(la0), 1e-12);
  const ScalarAdam& opt = agent.alpha_opt;
  EXPECT_EQ(opt.t, 4);
  EXPECT_NEAR((opt.m - 0.9 * 0.04) / 0.1, g_alpha, 1e-8) << "stored alpha gradient";
  EXPECT_NEAR((opt.v - 0.999 * 0.003) / 0.001, g_alpha * g_alpha, 1e-7);
  const double m = 0.9 * 0.04 + 0.1 * g_alpha, v = 0.999 * 0.003 + 0.001 * g_alpha * g_alpha;
  const double step =
      3e-4 / (1 - std::pow(0.9, 4)) * m / (std::sqrt(v) / std::sqrt(1 - std::pow(0.999, 4)) + 1e-8);
  EXPECT_NEAR(agent.log_alpha, la0 - step, 1e-12);

  // Polyak, every parameter of both targets: target = tau * new critic + (1 - tau) * old target.
  for (int i = 0; i < 2; ++i) {
    const std::vector<double> fresh = values(i == 0 ? agent.q1 : agent.q2),
                              old = values(i == 0 ? before.q1_target : before.q2_target),
                              got = values(i == 0 ? agent.q1_target : agent.q2_target);
    ASSERT_EQ(got.size(), fresh.size());
    std::vector<double> expected(fresh.size());
    for (size_t k = 0; k < fresh.size(); ++k) expected[k] = 0.005 * fresh[k] + 0.995 * old[k];
    EXPECT_LT(max_abs_difference(got, expected), 1e-15) << "target critic " << i + 1;
  }
}

}  // namespace
