// The oracle (controllers/oracle_controller.hpp, docs/oracle.md): its servo model against MuJoCo,
// an episode the shipped policy loses to a collision and the oracle does not, determinism across
// thread counts, and the spec's errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "controllers/obstacle_forecast.hpp"
#include "controllers/oracle_controller.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/geometry.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade_cli_test_util.hpp"
#include "eval/evaluator.hpp"
#include "sim/rng.hpp"
#include "sim/sim_state.hpp"
#include "sim/task_sampler.hpp"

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

// Runs two oracles of `spec` side by side, one given the episode `a`, the other `b`, on the same
// 40 cycles of inputs (the obstacle on a's path); the number of command entries that differ.
int commands_differ(const std::string& spec, const EpisodeSpec& a, const EpisodeSpec& b) {
  ControllerFactory f;
  EXPECT_TRUE(make_oracle_factory(spec, &f));
  std::unique_ptr<Controller> ca = f(), cb = f();
  ca->begin_episode(a);
  cb->begin_episode(b);
  RawInputs in = {};
  for (int j = 0; j < ur5e::kNumJoints; ++j) in.q[j] = static_cast<float>(a.q0[j]);
  for (int k = 0; k < 3; ++k) in.target[k] = static_cast<float>(a.target[k]);
  in.obstacle_radius = static_cast<float>(a.obstacle_radius);
  in.obstacle_new = 1;
  int differ = 0;
  for (int k = 0; k < 40; ++k) {
    double c[3];
    a.motion.nominal_position(k * spec::kControlDt, c);
    for (int i = 0; i < 3; ++i) in.obstacle_centre[i] = static_cast<float>(c[i]);
    double qa[ur5e::kNumJoints], qb[ur5e::kNumJoints];
    ca->step(in, qa);
    cb->step(in, qb);
    for (int j = 0; j < ur5e::kNumJoints; ++j) differ += qa[j] != qb[j];
  }
  return differ;
}

// obstacle=observed forecasts the obstacle from the measured centres only: an episode whose motion
// parameters are wrong (the true path it would otherwise read) gives the same commands bit for
// bit; in obstacle=truth mode the same pair does differ.
TEST(Oracle, ObservedModeReadsNoTruePath) {
  Rng episode = episode_rng(spec::kEvalSeedBase, 3);
  const EpisodeSpec truth = sample_episode(Dataset::k2d, episode);
  EpisodeSpec wrong = truth;
  wrong.motion.angular_speed *= 0.5;
  wrong.motion.phase += 1.0;
  wrong.motion.semi_axis1 += 0.1;
  EXPECT_EQ(commands_differ("oracle:" + kModel + ",obstacle=observed,horizon=20", truth, wrong), 0);
  EXPECT_GT(commands_differ("oracle:" + kModel + ",horizon=20,search=always", truth, wrong), 0);
}

TEST(Oracle, ObservedModeSpecErrors) {
  EXPECT_EQ(
      spec_error("oracle:" + kModel + ",obstacle=observed,forecast_window=25,margin_growth=0.1"),
      "");
  EXPECT_NE(spec_error("oracle:" + kModel + ",obstacle=future").find("obstacle='future'"),
            std::string::npos);
  EXPECT_NE(spec_error("oracle:" + kModel + ",forecast_window=5").find("forecast_window='5'"),
            std::string::npos);
  EXPECT_EQ(spec_error("oracle:" + kModel + ",guide=hold,substeps=off"), "");
  EXPECT_NE(spec_error("oracle:" + kModel + ",guide=apf").find("guide='apf'"), std::string::npos);
  EXPECT_NE(spec_error("oracle:" + kModel + ",substeps=2").find("substeps='2'"), std::string::npos);
  EXPECT_EQ(spec_error("oracle:" + kModel + ",obstacle=observed,forecast=turn"), "");
  EXPECT_NE(spec_error("oracle:" + kModel + ",forecast=kalman").find("forecast='kalman'"),
            std::string::npos);
}

// The forecast on exact and on noisy paths of the benchmark's kinds.
TEST(ObstacleForecast, LearnsCirclesAndLines) {
  const double dt = spec::kControlDt;
  auto circle = [](double t, double w, double out[3]) {
    out[0] = 0.5 + 0.2 * std::cos(w * t + 0.3);
    out[1] = 0.1 + 0.2 * std::sin(w * t + 0.3);
    out[2] = 0.4 + 0.1 * t;
  };
  for (double w : {2.0, 4.0 * M_PI, 8.0 * M_PI}) {
    ObstacleForecast f(40, dt);
    for (int k = 0; k < 30; ++k) {
      double c[3];
      circle(k * dt, w, c);
      f.add(c);
    }
    double p[3], truth[3];
    f.predict(0.25, p);
    circle(29 * dt + 0.25, w, truth);
    const double err =
        std::sqrt((p[0] - truth[0]) * (p[0] - truth[0]) + (p[1] - truth[1]) * (p[1] - truth[1]) +
                  (p[2] - truth[2]) * (p[2] - truth[2]));
    // The amplitude ridge biases slow turns, whose window holds a tenth of a circle (measured
    // 2.0 cm at 2 rad/s); fast ones much less (0.6 cm at 4 pi rad/s).
    EXPECT_LT(err, w < 5.0 ? 0.025 : 0.01) << "w " << w;
    if (w > 5.0) {
      EXPECT_TRUE(f.harmonic()) << "w " << w;
    }
  }
  // A straight path at 2 m/s: forecast 0.2 s ahead within 1 mm, whichever model wins.
  ObstacleForecast line(40, dt);
  const double nan = std::nan("");
  for (int k = 0; k < 30; ++k) {
    const double c[3] = {0.1 + 2.0 * k * dt, -0.3, 0.5 - 0.5 * k * dt};
    line.add(c);
    const double bad[3] = {nan, 0.0, 0.0};
    line.add(bad);  // skipped
  }
  EXPECT_EQ(line.samples(), 30);
  double p[3];
  line.predict(0.2, p);
  EXPECT_NEAR(p[0], 0.1 + 2.0 * (29 * dt + 0.2), 1e-3);
  EXPECT_NEAR(p[2], 0.5 - 0.5 * (29 * dt + 0.2), 1e-3);
  // The benchmark's 5 mm measurement noise on a 4 pi rad/s circle, 0.2 s ahead (a tenth of a
  // turn): within 5 cm on average once 40 samples are in, and far better than extrapolating the
  // velocity (the slope over the last 8 samples), which cuts the chord.
  Rng rng(11);
  ObstacleForecast noisy(40, dt);
  double sum = 0.0, sum_velocity = 0.0;
  int n = 0;
  std::vector<std::array<double, 3>> seen;
  auto distance3 = [](const double* a, const double* b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                     (a[2] - b[2]) * (a[2] - b[2]));
  };
  for (int k = 0; k < 80; ++k) {
    double c[3];
    circle(k * dt, 4.0 * M_PI, c);
    for (double& x : c) x += spec::kObstacleObsNoise * rng.normal();
    noisy.add(c);
    seen.push_back({c[0], c[1], c[2]});
    if (k < 40) continue;
    double q[3], truth[3], v[3];
    noisy.predict(0.2, q);
    circle(k * dt + 0.2, 4.0 * M_PI, truth);
    for (int a = 0; a < 3; ++a) {
      const double slope = (seen[k][a] - seen[k - 7][a]) / (7 * dt);
      v[a] = seen[k][a] + 0.2 * slope;
    }
    sum += distance3(q, truth);
    sum_velocity += distance3(v, truth);
    ++n;
  }
  EXPECT_LT(sum / n, 0.05);
  EXPECT_LT(sum, 0.5 * sum_velocity);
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
