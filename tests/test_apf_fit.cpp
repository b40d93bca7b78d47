// The APF on the host: ApfController in MuJoCo, the kinematic rollouts against MuJoCo, the Ceres
// fits (recovery of known parameters, determinism, cost decrease) and the parameter files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "apf/apf_fit.hpp"
#include "apf/apf_params_file.hpp"
#include "controllers/apf_controller.hpp"
#include "controllers/apf_supervised_controller.hpp"
#include "controllers/controller.hpp"
#include "evade/runtime/observation.hpp"
#include "eval/evaluator.hpp"
#include "sim/reach_env.hpp"

namespace {

using namespace evade;
constexpr int kJ = ur5e::kNumJoints;

std::shared_ptr<const SimModel> model() {
  static auto m = SimModel::load();
  return m;
}

EpisodeSpec training_episode(Dataset dataset, int index) {
  Rng rng = episode_rng(kApfTrainSeedBase, static_cast<uint64_t>(index));
  return sample_episode(dataset, rng);
}

// Parameters that keep every term of the APF active in the 2D episodes below.
ApfParams<double> known_params() {
  ApfParams<double> p;
  p.k_att = 6.0;
  p.v_max = 0.8;
  p.k_rep = 8e-4;
  p.d0 = 0.2;
  p.v_rep_max = 1.2;
  p.t_pred = 0.08;
  p.damping = 0.08;
  return p;
}

TEST(ApfRollout, ReplaysTheEnvironmentsObservations) {
  const EpisodeSpec spec = training_episode(Dataset::k2d, 3);
  const int horizon = 60;
  const ApfRolloutEpisode ep = make_rollout_episode(spec, horizon);
  ReachEnv env(model(), EnvOptions{});
  env.reset(spec);
  ApfController controller(known_params());
  controller.reset();
  ObsState state;
  obs_state_reset(&state);
  for (int t = 0; t < horizon && env.outcome() == Outcome::kRunning; ++t) {
    const RawInputs& in = env.inputs();
    float vel[3];
    obs_update_velocity(&state, in.obstacle_centre, vel);
    double q[kJ];
    env.sim().joint_positions(q);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(in.obstacle_centre[a], ep.observed_centre[t][a]) << "step " << t;
      EXPECT_EQ(vel[a], ep.observed_velocity[t][a]) << "step " << t;
      EXPECT_EQ(env.obstacle_position()[a], ep.obstacle[t][a]) << "step " << t;
    }
    for (int j = 0; j < kJ; ++j)
      EXPECT_EQ(in.q[j], static_cast<float>(q[j] + ep.joint_noise[t][j])) << "step " << t;
    double qdot[kJ];
    controller.step(in, qdot);
    env.step_velocity(qdot);
  }
}

TEST(ApfRollout, KinematicRolloutTracksMuJoCo) {
  // The fit's model: same outcome as the MuJoCo episode, joints within a few mrad early on.
  const ApfParams<double> p = known_params();
  int agree = 0;
  const int n = 6;
  for (int e = 0; e < n; ++e) {
    const EpisodeSpec spec = training_episode(Dataset::k2d, e);
    const ApfRolloutEpisode ep = make_rollout_episode(spec, 400);
    std::vector<std::array<double, kJ>> q_log;
    ApfRolloutInfo info;
    apf_rollout(p, ep, ApfRolloutCost{}, static_cast<double*>(nullptr), &info, &q_log);
    ReachEnv env(model(), EnvOptions{});
    env.reset(spec);
    ApfController controller(p);
    controller.reset();
    double worst = 0.0;
    while (env.outcome() == Outcome::kRunning && env.steps() < 400) {
      double qdot[kJ];
      controller.step(env.inputs(), qdot);
      env.step_velocity(qdot);
      double q[kJ];
      env.sim().joint_positions(q);
      if (env.steps() <= 30)
        for (int j = 0; j < kJ; ++j)
          worst = std::fmax(worst, std::fabs(q[j] - q_log[env.steps()][j]));
    }
    std::printf("episode %d: max joint difference over 30 steps %.3g rad\n", e, worst);
    // Measured 0.80 to 3.52 mrad (AMD EPYC): margin 1.5 mrad. The gap is the kinematic model's
    // (no servo dynamics), not rounding, so another CPU does not move it.
    EXPECT_LT(worst, 5e-3) << "episode " << e;
    const bool mj_success = env.outcome() == Outcome::kSuccess;
    const bool mj_collision = is_collision(env.outcome());
    agree += mj_success == (info.outcome == RolloutOutcome::kSuccess) &&
             mj_collision == (info.outcome == RolloutOutcome::kCollision);
  }
  std::printf("outcomes agree in %d of %d episodes\n", agree, n);
  EXPECT_GE(agree, n - 1);  // measured 6 of 6 (AMD EPYC): a margin of one episode
}

TEST(ApfFit, ImitationRecoversKnownParametersFromMuJoCoEpisodes) {
  // Episodes generated in MuJoCo by the (float) ApfController with known parameters; the
  // imitation fit starts far away and must find them again.
  const ApfParams<double> truth = known_params();
  std::vector<ApfDemoStep> demos;
  for (int e = 0; e < 6; ++e) {
    ReachEnv env(model(), EnvOptions{});
    env.reset(training_episode(Dataset::k2d, e));
    ApfController controller(truth);
    controller.reset();
    ObsState state;
    obs_state_reset(&state);
    while (env.outcome() == Outcome::kRunning && env.steps() < 150) {
      const RawInputs& in = env.inputs();
      ApfDemoStep d;
      float vel[3];
      obs_update_velocity(&state, in.obstacle_centre, vel);
      for (int j = 0; j < kJ; ++j) d.q[j] = in.q[j];
      for (int a = 0; a < 3; ++a) {
        d.target[a] = in.target[a];
        d.centre[a] = in.obstacle_centre[a];
        d.velocity[a] = vel[a];
      }
      d.radius = in.obstacle_radius;
      controller.step(in, d.qdot);
      demos.push_back(d);
      env.step_velocity(d.qdot);
    }
  }
  ASSERT_GT(demos.size(), 300u);
  ApfParams<double> start = truth;
  const double factors[kApfNumParams] = {0.4, 2.0, 3.0, 0.6, 1.8, 0.5, 2.5};
  for (int i = 0; i < kApfNumParams; ++i) apf_param(start, i) *= factors[i];
  ApfSolveOptions o;
  o.max_iterations = 100;
  o.function_tolerance = 1e-14;
  const ApfSolveResult r = fit_apf_imitation(demos, start, o);
  ASSERT_TRUE(r.usable) << r.termination;
  EXPECT_LT(r.final_cost, 1e-6 * r.initial_cost);
  for (int i = 0; i < kApfNumParams; ++i)
    EXPECT_NEAR(apf_param(r.params, i), apf_param(truth, i), 2e-3 * apf_param(truth, i))
        << kApfParamInfo[i].name;
}

ApfFitOptions tiny_fit_options() {
  ApfFitOptions o;
  o.dataset = Dataset::k1d;
  o.train_seeds = 1;
  o.train_episodes = 6;
  o.horizon = 120;
  o.starts = 2;
  o.solve.max_iterations = 4;
  o.validation_seeds = 1;
  o.validation_episodes = 4;
  o.screen = 0;
  o.threads = 2;
  o.progress = false;
  return o;
}

TEST(ApfFit, TaskFitLowersTheRolloutCostAndValidates) {
  const ApfFitOptions o = tiny_fit_options();
  const ApfFitSummary s = fit_apf(o, model());
  ASSERT_EQ(s.starts.size(), 2u);
  ASSERT_GE(s.best, 0);
  for (const ApfFitStart& st : s.starts) {
    EXPECT_TRUE(st.solve.usable) << st.solve.termination;
    EXPECT_LE(st.solve.final_cost, st.solve.initial_cost);
    EXPECT_NEAR(st.rollout_after.cost, st.solve.final_cost, 1e-9 * (1 + st.solve.final_cost));
    EXPECT_EQ(apf_first_invalid_param(st.solve.params), -1);
  }
  // Without screening, start 0 is the hand-picked parameters.
  for (int i = 0; i < kApfNumParams; ++i)
    EXPECT_EQ(apf_param(s.starts[0].initial, i), kApfParamInfo[i].hand_picked);
  // The file records what the issue asks for, and loads back.
  const nlohmann::json j = apf_fit_to_json(o, s);
  EXPECT_EQ(j["dataset"], "1d");
  EXPECT_EQ(j["seeds"][0], kApfTrainSeedBase);
  EXPECT_EQ(j["validation"]["seeds"][0], kApfValidationSeedBase);
  EXPECT_TRUE(j["validation"].contains("success"));
  EXPECT_TRUE(j.contains("wall_time_s"));
  const std::string path = testing::TempDir() + "apf_fit_roundtrip.json";
  std::ofstream(path) << j.dump(1);
  const ApfParamFile f = load_apf_param_file(path);
  for (int i = 0; i < kApfNumParams; ++i) EXPECT_EQ(apf_param(f.params, i), apf_param(s.params, i));
  EXPECT_EQ(f.dataset, "1d");
  std::remove(path.c_str());
}

TEST(ApfFit, DeterministicForASeed) {
  ApfFitOptions o = tiny_fit_options();
  o.seed = 7;
  o.screen = 6;
  const ApfFitSummary a = fit_apf(o, model());
  o.threads = 1;  // the evaluator's thread count must not matter either
  const ApfFitSummary b = fit_apf(o, model());
  ASSERT_EQ(a.starts.size(), b.starts.size());
  EXPECT_EQ(a.best, b.best);
  for (size_t k = 0; k < a.starts.size(); ++k) {
    EXPECT_EQ(a.starts[k].solve.final_cost, b.starts[k].solve.final_cost);
    EXPECT_EQ(a.starts[k].validation.success, b.starts[k].validation.success);
    for (int i = 0; i < kApfNumParams; ++i) {
      EXPECT_EQ(apf_param(a.starts[k].initial, i), apf_param(b.starts[k].initial, i));
      EXPECT_EQ(apf_param(a.starts[k].solve.params, i), apf_param(b.starts[k].solve.params, i));
    }
  }
  o.seed = 8;  // another seed draws other candidates
  const std::vector<ApfRolloutEpisode> episodes = apf_training_episodes(o);
  const std::vector<ApfParams<double>> c = apf_fit_starts(o, episodes);
  o.seed = 7;
  const std::vector<ApfParams<double>> d = apf_fit_starts(o, episodes);
  ASSERT_EQ(c.size(), 2u);
  bool differ = false;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < kApfNumParams; ++i)
      differ = differ || apf_param(c[k], i) != apf_param(d[k], i);
  EXPECT_TRUE(differ);
  for (int i = 0; i < kApfNumParams; ++i)
    EXPECT_EQ(apf_param(d[1], i), apf_param(a.starts[1].initial, i));
}

TEST(ApfFit, WarmStartsComeFirstAndCountInTheBudget) {
  ApfFitOptions o = tiny_fit_options();
  o.starts = 3;  // screen = 0: no rollouts, the candidates are the hand-picked ones then draws
  const std::vector<ApfParams<double>> plain = apf_fit_starts(o, {});
  ApfParams<double> warm = known_params();
  warm.d0 = 10.0;  // outside the admissible range: clipped like every start
  o.warm_starts = {warm};
  const std::vector<ApfParams<double>> with = apf_fit_starts(o, {});
  ASSERT_EQ(plain.size(), 3u);
  ASSERT_EQ(with.size(), 3u);
  EXPECT_EQ(with[0].k_att, warm.k_att);
  EXPECT_EQ(with[0].d0, 0.5);  // the upper end of d0's range
  for (int k = 1; k < 3; ++k)  // then the candidates, in their order, one fewer
    for (int i = 0; i < kApfNumParams; ++i)
      EXPECT_EQ(apf_param(with[k], i), apf_param(plain[k - 1], i));
}

// --- parameter files -------------------------------------------------------------------------

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string load_error(const std::string& text) {
  const std::string path = write_temp("apf_bad.json", text);
  try {
    load_apf_param_file(path);
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;  // every message names the file
    return msg;
  }
  ADD_FAILURE() << "no error for " << text;
  return "";
}

const char* kGoodParams =
    "\"k_att\": 5, \"v_max\": 1.5, \"k_rep\": 0.0005, \"d0\": 0.1, \"v_rep_max\": 2, \"t_pred\": "
    "0.1, \"damping\": 0.05";

TEST(ApfParamFile, LoadsAGoodFile) {
  const std::string path =
      write_temp("apf_good.json",
                 std::string("{\"dataset\": \"3d\", \"params\": {") + kGoodParams + "}, \"x\": 1}");
  const ApfParamFile f = load_apf_param_file(path);
  EXPECT_EQ(f.dataset, "3d");
  EXPECT_EQ(f.params.k_att, 5.0);
  EXPECT_EQ(f.params.damping, 0.05);
  EXPECT_NO_THROW(make_controller_factory("apf:" + path)()->reset());
}

TEST(ApfParamFile, BadFilesGiveClearErrors) {
  auto has = [](const std::string& msg, const std::string& part) {
    EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
  };
  has(load_error("{\"params\": {"), "not valid JSON");
  has(load_error("[1, 2]"), "top level must be a JSON object");
  has(load_error("{\"dataset\": \"1d\"}"), "missing key params");
  has(load_error("{\"params\": 3}"), "\"params\" must be an object");
  std::string msg = load_error("{\"params\": {\"k_att\": 5, \"v_max\": 1.5}}");
  has(msg, "missing key params.k_rep");
  msg = load_error(std::string("{\"params\": {") + kGoodParams + ", \"k_zap\": 1}}");
  has(msg, "unknown key params.k_zap");
  has(msg, "known: k_att, v_max");
  msg = load_error(
      "{\"params\": {\"k_att\": \"fast\", \"v_max\": 1.5, \"k_rep\": 0.0005, \"d0\": 0.1, "
      "\"v_rep_max\": 2, \"t_pred\": 0.1, \"damping\": 0.05}}");
  has(msg, "params.k_att must be a number, got \"fast\"");
  msg = load_error(
      "{\"params\": {\"k_att\": 5, \"v_max\": 1.5, \"k_rep\": 0.0005, \"d0\": -0.1, "
      "\"v_rep_max\": 2, \"t_pred\": 0.1, \"damping\": 0.05}}");
  has(msg, "params.d0 = -0.10000000000000001 is outside the admissible range [0.01, 0.5] m");
  msg = load_error(
      "{\"params\": {\"k_att\": 5, \"v_max\": 1.5, \"k_rep\": 0.0005, \"d0\": 0.1, "
      "\"v_rep_max\": 2, \"t_pred\": 1e999, \"damping\": 0.05}}");
  has(msg, "not valid JSON");
  has(msg, "number overflow");
  msg = load_error(std::string("{\"dataset\": \"4d\", \"params\": {") + kGoodParams + "}}");
  has(msg, "dataset = \"4d\" is not one of");
  // A missing file, through the controller factory as `evade eval` sees it.
  try {
    make_controller_factory("apf:/nonexistent/apf.json");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const std::invalid_argument& e) {
    has(e.what(), "apf params '/nonexistent/apf.json': cannot open the file");
  }
}

// --- the supervised controller in the evaluator ----------------------------------------------

TEST(ApfSupervised, ParsesTheControllerSpecs) {
  SupervisedSpec s;
  EXPECT_FALSE(parse_supervised_spec("apf:x.json", &s));
  ASSERT_TRUE(parse_supervised_spec("policy+apf:models/p.safetensors,models/apf_2d.json", &s));
  EXPECT_EQ(s.primary, "policy:models/p.safetensors");
  EXPECT_EQ(s.apf_params, "models/apf_2d.json");
  EXPECT_LT(s.apf_clearance, 0.0f);
  ASSERT_TRUE(parse_supervised_spec("supervised:scripted,a.json,clearance=0.04,hold=3", &s));
  EXPECT_EQ(s.primary, "scripted");
  EXPECT_FLOAT_EQ(s.apf_clearance, 0.04f);
  EXPECT_EQ(s.apf_hold_cycles, 3);
  EXPECT_EQ(s.arithmetic, "");
  ASSERT_TRUE(parse_supervised_spec("policy+apf:p.safetensors,a.json,arithmetic=fma", &s));
  EXPECT_EQ(s.arithmetic, "fma");
  EXPECT_EQ(s.primary, "policy:p.safetensors");
  for (const char* bad : {"policy+apf:only_model", "supervised:scripted,a.json,clearance=-1",
                          "supervised:scripted,a.json,hold=x", "supervised:scripted,a.json,speed=3",
                          "supervised:,a.json", "policy+apf:p.safetensors,a.json,arithmetic=fast",
                          "supervised:scripted,a.json,arithmetic=fma"})
    EXPECT_THROW(parse_supervised_spec(bad, &s), std::invalid_argument) << bad;
  EXPECT_THROW(make_controller_factory("supervised:scripted,/nonexistent.json"),
               std::invalid_argument);
  EXPECT_THROW(make_controller_factory("supervised:warp,/nonexistent.json"), std::invalid_argument);
}

TEST(ApfSupervised, CountsTheSourcesOverAnEvaluation) {
  const std::string path =
      write_temp("apf_sup.json", std::string("{\"params\": {") + kGoodParams + "}}");
  SupervisedSpec spec;
  ASSERT_TRUE(parse_supervised_spec("supervised:scripted," + path + ",clearance=0.05", &spec));
  auto usage = std::make_shared<SupervisorUsage>();
  EvalOptions o;
  o.dataset = Dataset::k2d;
  o.seeds = 1;
  o.episodes = 10;
  o.threads = 2;
  const EvalReport r = evaluate(make_supervised_factory(spec, usage), o, model());
  long long steps = 0;
  for (const EpisodeResult& e : r.episodes) steps += e.steps;
  EXPECT_EQ(usage->cycles.load(), steps);
  EXPECT_EQ(usage->source[0].load() + usage->source[1].load() + usage->source[2].load(), steps);
  EXPECT_GT(usage->source[static_cast<int>(SupervisorSource::kApf)].load(),
            0);  // the obstacle comes close
  EXPECT_EQ(usage->source[static_cast<int>(SupervisorSource::kStop)].load(), 0);  // clean inputs
  const nlohmann::json j = usage->to_json();
  EXPECT_EQ(j["cycles"], steps);
  EXPECT_TRUE(j["reason"].contains("clearance-low"));
  EXPECT_NE(usage->format().find("Supervisor: policy"), std::string::npos);
}

}  // namespace
