// The oracle (controllers/oracle_controller.hpp, docs/oracle.md): its servo model against MuJoCo,
// an episode the shipped policy loses to a collision and the oracle does not, determinism across
// thread counts, and the spec's errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "controllers/oracle_controller.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/geometry.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade_cli_test_util.hpp"
#include "eval/evaluator.hpp"
#include "sim/sim_state.hpp"

namespace evade {
namespace {

const std::string kModel = std::string(EVADE_SOURCE_DIR) + "/models/policy.safetensors";

std::shared_ptr<const SimModel> model() {
  static auto m = SimModel::load();
  return m;
}

EvalReport run(const std::string& controller, Dataset dataset, uint64_t seed, int episodes,
               int threads) {
  EvalOptions o;
  o.dataset = dataset;
  o.seeds = 1;
  o.episodes = episodes;
  o.seed_base = seed;
  o.threads = threads;
  return evaluate(make_controller_factory(controller), o, model());
}

// The oracle's model of the robot: per 2 ms the servo command ramps toward the command by at
// most 40 rad/s^2 * 2 ms and q integrates it. MuJoCo's velocity servos lag it by about M/kv
// (~1 ms), so every change of speed leaves q behind by about that lag times the change: over
// 0.5 s of full-speed reversals of every joint (far harsher than any episode) the joints stay
// within 5 mrad and the flange within 5 mm of the model (measured 3.7 mrad). The oracle
// re-estimates q from the measurement every cycle, so the error never accumulates.
TEST(Oracle, ServoModelTracksMuJoCo) {
  SimState sim(model());
  double q[ur5e::kNumJoints], servo[ur5e::kNumJoints] = {};
  for (int j = 0; j < ur5e::kNumJoints; ++j) q[j] = spec::kStartPose[j];
  sim.reset(q);
  const double dmax = spec::kMaxJointAccel * spec::kPhysicsDt;
  double worst = 0.0, worst_flange = 0.0;
  for (int k = 0; k < 50; ++k) {
    double u[ur5e::kNumJoints];
    for (int j = 0; j < ur5e::kNumJoints; ++j)
      u[j] = spec::kMaxJointSpeed *
             ((k / 10 + j) % 3 == 0 ? 1.0 : ((k / 10 + j) % 3 == 1 ? -1.0 : 0.3));
    for (int s = 0; s < spec::kSubsteps; ++s) {
      sim.step_physics(u);
      for (int j = 0; j < ur5e::kNumJoints; ++j) {
        servo[j] += std::clamp(u[j] - servo[j], -dmax, dmax);
        q[j] += servo[j] * spec::kPhysicsDt;
      }
    }
    double qs[ur5e::kNumJoints];
    sim.joint_positions(qs);
    for (int j = 0; j < ur5e::kNumJoints; ++j) worst = std::max(worst, std::abs(qs[j] - q[j]));
    FkResult<double> a, b;
    forward_kinematics(qs, &a);
    forward_kinematics(q, &b);
    worst_flange = std::max(worst_flange, distance(a.frame[6].p, b.frame[6].p));
  }
  EXPECT_LT(worst, 5e-3);         // rad
  EXPECT_LT(worst_flange, 5e-3);  // m
}

// Seed 1000000000, combined dataset, episode 0: the shipped policy hits the circling obstacle
// at step 48; the oracle, guided by the same policy, reaches the target at step 43.
constexpr int kPolicyCollides = 0;

TEST(Oracle, AvoidsACollisionOfThePolicy) {
  const EvalReport policy =
      run("policy:" + kModel, Dataset::kCombined, spec::kEvalSeedBase, kPolicyCollides + 1, 1);
  ASSERT_TRUE(is_collision(policy.episodes.back().outcome));
  const EvalReport oracle =
      run("oracle:" + kModel, Dataset::kCombined, spec::kEvalSeedBase, kPolicyCollides + 1, 1);
  EXPECT_EQ(oracle.episodes.back().outcome, Outcome::kSuccess);
}

TEST(Oracle, SameEpisodesForAnyThreadCount) {
  const std::string spec = "oracle:" + kModel + ",horizon=20,candidates=6";
  const EvalReport a = run(spec, Dataset::k2d, 7, 4, 1);
  const EvalReport b = run(spec, Dataset::k2d, 7, 4, 2);
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (size_t i = 0; i < a.episodes.size(); ++i) {
    EXPECT_EQ(a.episodes[i].outcome, b.episodes[i].outcome) << i;
    EXPECT_EQ(a.episodes[i].steps, b.episodes[i].steps) << i;
    EXPECT_EQ(a.episodes[i].min_clearance, b.episodes[i].min_clearance) << i;
    EXPECT_EQ(a.episodes[i].episode_return, b.episodes[i].episode_return) << i;
  }
}

// The message of the std::invalid_argument that making the factory throws ("" if none).
std::string spec_error(const std::string& spec) {
  try {
    make_controller_factory(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Oracle, BadSpecsNameTheArgument) {
  EXPECT_EQ(spec_error("oracle:" + kModel + ",horizon=30,margin=0.01,search=always"), "");
  EXPECT_NE(spec_error("oracle:/nonexistent.safetensors").find("/nonexistent.safetensors"),
            std::string::npos);
  EXPECT_NE(spec_error("oracle:" + kModel + ",horizon=0").find("horizon='0'"), std::string::npos);
  EXPECT_NE(spec_error("oracle:" + kModel + ",margin=x").find("margin='x'"), std::string::npos);
  EXPECT_NE(spec_error("oracle:" + kModel + ",search=sometimes").find("search='sometimes'"),
            std::string::npos);
  EXPECT_NE(spec_error("oracle:" + kModel + ",depth=3").find("unknown key 'depth'"),
            std::string::npos);
  EXPECT_NE(spec_error("oracle:").find("empty argument"), std::string::npos);
  EXPECT_NE(spec_error("oracle:" + kModel + "," + kModel).find("not KEY=VALUE"), std::string::npos);
}

// Wrappers pass the episode on, so the oracle runs under the filter and the supervisor too
// (supervised: splits its argument at commas, so its oracle takes no options).
TEST(Oracle, RunsInsideTheFilterAndTheSupervisor) {
  const std::string apf = std::string(EVADE_SOURCE_DIR) + "/models/apf_combined.json";
  const std::string guide = "oracle:" + kModel + ",horizon=20,candidates=6";
  for (const std::string& spec :
       {"filter:" + guide + "," + std::string(EVADE_SOURCE_DIR) + "/models/safety_filter.json",
        "supervised:oracle:" + kModel + "," + apf}) {
    const EvalReport r = run(spec, Dataset::k2d, spec::kEvalSeedBase, 2, 1);
    EXPECT_EQ(r.episodes.size(), 2u) << spec;
  }
}

TEST(Oracle, StepWithoutEpisodeThrows) {
  ControllerFactory f;
  ASSERT_TRUE(make_oracle_factory("oracle:" + kModel, &f));
  auto c = f();
  RawInputs in = {};
  double qdot[ur5e::kNumJoints];
  EXPECT_THROW(c->step(in, qdot), std::logic_error);
}

TEST(Oracle, CliExitsTwoOnABadSpec) {
  const auto r = evade_test::run_evade("eval --controller oracle:" + kModel +
                                       ",horizon=-1 --dataset 2d --seeds 1 --episodes 1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("horizon"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace evade
