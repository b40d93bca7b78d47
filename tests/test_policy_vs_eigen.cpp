// The bit-exact evaluators against the trainer's own Eigen forward pass
// (SacAgent<float>::deterministic_action: Eigen GEMMs in their own summation order, FMA where the
// CPU has it, Eigen's tanh). Same weights both ways; the actions differ by at most
// kEigenTolerance (docs/codegen.md records the measured maxima).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "codegen_test_rich.hpp"
#include "evade/codegen/prepared_policy.hpp"
#include "evade/model_file/policy_model.hpp"
#include "evade_shipped_policy.hpp"
#include "sac/sac_agent.hpp"

namespace {

using evade::sac::Mat;
// Measured 2.72e-7 (trainer agent) and 2.38e-7 (rich model) on AMD EPYC, -march=native: a
// margin of 37x.
constexpr double kEigenTolerance = 1e-5;
// The trained shipped model is far steeper than freshly initialised ones (normalised inputs up to
// the clip of 10, trained weights), so the same rounding differences reach the actions ~100x
// larger (measured 1.75e-5 on AMD EPYC, 2.6e-5 on the CPU of docs/codegen.md: a margin of 3.8x
// at the worst); still four orders below any layout or weight-order mistake.
constexpr double kTrainedTolerance = 1e-4;

// The actor as a model file would hold it (what Trainer::export_policy writes).
evade::PolicyModel model_from_agent(const evade::sac::SacAgent<float>& agent,
                                    const std::string& layout) {
  evade::PolicyModel m;
  m.layout_name = layout;
  m.obs_dim = agent.options.obs_dim;
  m.hidden = agent.options.hidden;
  for (const auto& l : agent.actor_latent.layers) {
    std::vector<float> w;
    for (Eigen::Index r = 0; r < l.W.rows(); ++r)
      for (Eigen::Index c = 0; c < l.W.cols(); ++c) w.push_back(l.W(r, c));
    m.weights.push_back(w);
    m.biases.emplace_back(l.b.data(), l.b.data() + l.b.size());
  }
  const auto& head = agent.actor_head.layers[0];
  for (int j = 0; j < 6; ++j) {
    for (Eigen::Index c = 0; c < head.W.cols(); ++c) {
      m.mu_w.push_back(head.W(j, c));
      m.log_std_w.push_back(head.W(6 + j, c));
    }
    m.mu_b.push_back(head.b(j));
    m.log_std_b.push_back(head.b(6 + j));
  }
  return m;
}

// An agent whose actor has a model's weights.
evade::sac::SacAgent<float> agent_from_model(const evade::PolicyModel& m) {
  evade::sac::SacOptions o;
  o.obs_dim = m.obs_dim;
  o.hidden = m.hidden;
  evade::Rng rng(1);
  evade::sac::SacAgent<float> agent(o, rng);
  int in = m.obs_dim;
  for (size_t k = 0; k < m.hidden.size(); ++k) {
    auto& l = agent.actor_latent.layers[k];
    for (int r = 0; r < m.hidden[k]; ++r)
      for (int c = 0; c < in; ++c) l.W(r, c) = m.weights[k][static_cast<size_t>(r) * in + c];
    for (int r = 0; r < m.hidden[k]; ++r) l.b(r) = m.biases[k][static_cast<size_t>(r)];
    in = m.hidden[k];
  }
  auto& head = agent.actor_head.layers[0];
  for (int j = 0; j < 6; ++j) {
    for (int c = 0; c < in; ++c) {
      head.W(j, c) = m.mu_w[static_cast<size_t>(j) * in + c];
      head.W(6 + j, c) = m.log_std_w[static_cast<size_t>(j) * in + c];
    }
    head.b(j) = m.mu_b[static_cast<size_t>(j)];
    head.b(6 + j) = m.log_std_b[static_cast<size_t>(j)];
  }
  return agent;
}

// Observations [obs_dim x n], column k scaled by one of a few magnitudes.
Mat<float> random_observations(int obs_dim, int n, uint64_t seed) {
  evade::Rng rng(seed);
  const double scales[] = {0.1, 1.0, 2.0, 4.0};
  Mat<float> obs(obs_dim, n);
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < obs_dim; ++i)
      obs(i, k) = static_cast<float>(scales[k % 4] * rng.uniform(-1.0, 1.0));
  return obs;
}

// Max |a - b| over a batch, evaluating `ours` one observation at a time.
template <class F>
double max_difference(const Mat<float>& obs, const Mat<float>& eigen_actions, F ours) {
  double worst = 0.0;
  for (Eigen::Index k = 0; k < obs.cols(); ++k) {
    float action[6];
    ours(&obs(0, k), action);
    for (int j = 0; j < 6; ++j)
      worst = std::max(worst, std::fabs(static_cast<double>(action[j]) - eigen_actions(j, k)));
  }
  return worst;
}

// The trainer's deterministic actions for raw observations: the trainer normalises in double
// (ObsNormalizer::normalize) before the actor; the generated code multiplies by
// float(1 / sqrt(var + eps)) in float.
Mat<float> trainer_actions(const evade::PolicyModel& model, const Mat<float>& raw) {
  evade::sac::SacAgent<float> agent = agent_from_model(model);
  Mat<float> normalised = raw;
  if (model.has_obs_norm) {
    for (Eigen::Index k = 0; k < raw.cols(); ++k)
      for (int i = 0; i < model.obs_dim; ++i) {
        const double z = (raw(i, k) - static_cast<double>(model.obs_mean[i])) /
                         std::sqrt(static_cast<double>(model.obs_var[i]) + model.obs_norm_eps);
        normalised(i, k) = static_cast<float>(std::clamp(z, -model.obs_clip, model.obs_clip));
      }
  }
  return agent.deterministic_action(normalised);
}

TEST(PolicyVsEigen, ReferenceEvaluatorOnATrainerAgent) {
  evade::sac::SacOptions o;  // 20 -> 512 -> 256 -> 6, PyTorch initialisation
  evade::Rng rng(42);
  evade::sac::SacAgent<float> agent(o, rng);
  const evade::PreparedPolicy reference(model_from_agent(agent, "paper"));
  const Mat<float> obs = random_observations(20, 2000, 7);
  const Mat<float> eigen_actions = agent.deterministic_action(obs);
  const double worst =
      max_difference(obs, eigen_actions, [&](const float* x, float* a) { reference.eval(x, a); });
  std::printf("reference evaluator vs Eigen, trainer agent: max |diff| = %.3g\n", worst);
  EXPECT_LE(worst, kEigenTolerance);
}

TEST(PolicyVsEigen, GeneratedShippedPolicy) {
  const evade::PolicyModel model =
      evade::read_policy_model(EVADE_SOURCE_DIR "/models/policy.safetensors");
  const Mat<float> obs = random_observations(model.obs_dim, 2000, 8);
  const double worst =
      max_difference(obs, trainer_actions(model, obs),
                     [](const float* x, float* a) { evade_shipped_policy::policy(x, a); });
  std::printf("generated shipped policy vs Eigen: max |diff| = %.3g\n", worst);
  EXPECT_LE(worst, kTrainedTolerance);
  // Not vacuous: the two really are different computations.
  EXPECT_GT(worst, 0.0);
}

TEST(PolicyVsEigen, GeneratedRichPolicyWithNormalisation) {
  const evade::PolicyModel model = evade::read_policy_model(EVADE_TEST_RICH_MODEL);
  ASSERT_TRUE(model.has_obs_norm);
  const Mat<float> raw = random_observations(32, 2000, 9);
  const Mat<float> eigen_actions = trainer_actions(model, raw);
  const double worst = max_difference(
      raw, eigen_actions, [](const float* x, float* a) { codegen_test_rich::policy(x, a); });
  std::printf("generated rich policy (normalised) vs Eigen: max |diff| = %.3g\n", worst);
  EXPECT_LE(worst, kEigenTolerance);
}

}  // namespace
