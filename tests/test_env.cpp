// The benchmark episode: rules and rewards in hand-built situations, reachability with the
// scripted servo, observation builder vs MuJoCo, determinism across thread counts.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <random>

#include "controllers/scripted_controller.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/observation.hpp"
#include "eval/evaluator.hpp"
#include "sim/reach_env.hpp"
#include "sim/vec_env.hpp"

namespace {

using namespace evade;

std::shared_ptr<const SimModel> model() {
  static auto m = SimModel::load();
  return m;
}

// An episode with the robot at q, a stationary obstacle at `obstacle` and the given target.
EpisodeSpec hand_built(const double q[6], const double target[3], const double obstacle[3],
                       double radius) {
  EpisodeSpec e;
  for (int j = 0; j < 6; ++j) e.q0[j] = q[j];
  for (int a = 0; a < 3; ++a) e.target[a] = target[a];
  e.obstacle_radius = radius;
  e.motion.type = MotionType::kCircular;  // zero radius: a circle that stays at its centre
  for (int a = 0; a < 3; ++a) e.motion.frame.origin[a] = obstacle[a];
  e.motion.frame.e1[0] = e.motion.frame.e2[1] = e.motion.frame.e3[2] = 1.0;
  e.motion.angular_speed = 1.0;
  e.noise_seed = 99;
  return e;
}

EnvOptions quiet_options() {
  EnvOptions o;
  o.observation_noise = false;
  o.action_noise = false;
  return o;
}

const double kZero[6] = {0, 0, 0, 0, 0, 0};
const double kFar[3] = {5.0, 5.0, 5.0};

double ee_distance(const ReachEnv& env) {
  const double* ee = env.ee_position();
  const double* t = env.episode().target;
  return std::sqrt((ee[0] - t[0]) * (ee[0] - t[0]) + (ee[1] - t[1]) * (ee[1] - t[1]) +
                   (ee[2] - t[2]) * (ee[2] - t[2]));
}

TEST(EpisodeRules, SuccessGivesProximityPlusBonus) {
  FkResult<double> fk;
  forward_kinematics(spec::kStartPose, &fk);
  const double target[3] = {fk.frame[6].p.x + 0.03, fk.frame[6].p.y, fk.frame[6].p.z};
  ReachEnv env(model(), quiet_options());
  env.reset(hand_built(spec::kStartPose, target, kFar, 0.05));
  const StepResult r = env.step_action(kZero);
  EXPECT_EQ(r.outcome, Outcome::kSuccess);
  const RewardWeights w;
  const double d = ee_distance(env);
  EXPECT_NEAR(r.reward, w.alpha * std::pow(1 - d, 3) + w.beta * (spec::kMaxSteps - 1) + w.gamma,
              1e-9);
}

TEST(EpisodeRules, ObstacleCollisionIsPenalised) {
  FkResult<double> fk;
  forward_kinematics(spec::kStartPose, &fk);
  const double on_arm[3] = {fk.points[1].x, fk.points[1].y, fk.points[1].z};  // upper arm
  const double target[3] = {0.6, -0.4, 0.2};
  ReachEnv env(model(), quiet_options());
  env.reset(hand_built(spec::kStartPose, target, on_arm, 0.05));
  const StepResult r = env.step_action(kZero);
  EXPECT_EQ(r.outcome, Outcome::kCollisionObstacle);
  EXPECT_LT(env.min_clearance(), 0.0);
  const RewardWeights w;
  EXPECT_NEAR(r.reward,
              w.alpha * std::pow(1 - ee_distance(env), 3) - w.delta * (spec::kMaxSteps - 1), 1e-9);
}

TEST(EpisodeRules, SelfCollision) {
  const double folded[6] = {2.54, -0.3, 2.7, 0, -1.57, 0};  // forearm folded onto the base
  const double target[3] = {0.6, -0.4, 0.2};
  ReachEnv env(model(), quiet_options());
  env.reset(hand_built(folded, target, kFar, 0.05));
  const StepResult r = env.step_action(kZero);
  EXPECT_EQ(r.outcome, Outcome::kCollisionSelf);
  EXPECT_NEAR(r.reward,
              std::pow(1 - ee_distance(env), 3) - RewardWeights().delta * (spec::kMaxSteps - 1),
              1e-9);
}

TEST(EpisodeRules, FloorCollision) {
  const double down[6] = {0, 0, ur5e::kPi / 2, 0, 0, 0};  // forearm pointing through the floor
  const double target[3] = {0.6, -0.4, 0.2};
  ReachEnv env(model(), quiet_options());
  env.reset(hand_built(down, target, kFar, 0.05));
  EXPECT_EQ(env.step_action(kZero).outcome, Outcome::kCollisionFloor);
}

// Benchmark v2, item 1: an obstacle that crosses the upper arm between two control steps, clear
// of it at both, is a collision at the substep where it touches.
TEST(EpisodeRulesV2, ContactBetweenControlStepsEndsTheEpisode) {
  FkResult<double> fk;
  forward_kinematics(spec::kStartPose, &fk);
  const Vec3<double> p = fk.points[1];  // upper arm, mid-way
  const Vec3<double> axis = fk.points[0] - fk.points[2];
  const Vec3<double> x{1.0, 0.0, 0.0};
  const Vec3<double> e2 = (1.0 / std::sqrt(norm_squared(cross(axis, x)))) * cross(axis, x);
  const Vec3<double> e1n = cross(e2, axis);
  const Vec3<double> e1 = (1.0 / std::sqrt(norm_squared(e1n))) * e1n;
  // A circle of radius 0.3 through p, perpendicular to the arm: at the ends of control step 2
  // the sphere sits at angles pi -+ 0.4 (0.119 m from p), and crosses p in between.
  const double R = 0.3, delta = 0.4;
  const double target[3] = {0.6, -0.4, 0.2};
  EpisodeSpec e = hand_built(spec::kStartPose, target, kFar, 0.02);
  const Vec3<double> centre = p + R * e1;
  for (int a = 0; a < 3; ++a) {
    e.motion.frame.origin[a] = a == 0 ? centre.x : a == 1 ? centre.y : centre.z;
    e.motion.frame.e1[a] = a == 0 ? e1.x : a == 1 ? e1.y : e1.z;
    e.motion.frame.e2[a] = a == 0 ? e2.x : a == 1 ? e2.y : e2.z;
  }
  e.motion.semi_axis1 = e.motion.semi_axis2 = R;
  e.motion.angular_speed = 2.0 * delta / spec::kControlDt;
  e.motion.phase = ur5e::kPi - 3.0 * delta;
  ReachEnv env(model(), quiet_options());
  env.reset(e);
  EXPECT_EQ(env.step_action(kZero).outcome, Outcome::kRunning);
  EXPECT_GT(env.min_clearance(), 0.01);
  EXPECT_EQ(env.contact(), nullptr);
  EXPECT_EQ(env.step_action(kZero).outcome, Outcome::kCollisionObstacle);
  const ContactReport* c = env.contact();
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->kind, ContactKind::kObstacle);
  EXPECT_STREQ(ur5e::kCapsules[c->capsule].name, "upper_arm");
  EXPECT_EQ(c->step, 2);
  EXPECT_GE(c->substep, 1);
  EXPECT_LT(c->substep, spec::kSubsteps);  // between the control steps
  EXPECT_NEAR(c->time, spec::kControlDt + c->substep * spec::kPhysicsDt, 1e-12);
  EXPECT_LE(c->depth, 0.0);
  EXPECT_DOUBLE_EQ(env.min_clearance(), c->depth);
  // The robot stands still: a standstill contact, hit at the obstacle's speed (R w = 24 m/s,
  // plus the perturbation's drift).
  EXPECT_FALSE(c->moving);
  EXPECT_LT(c->robot_speed, spec::kMovingContactSpeed);
  EXPECT_NEAR(c->relative_speed, R * e.motion.angular_speed, 1.0);
  // The contact point is on the upper arm's surface, near p.
  const Vec3<double> cp{c->point[0], c->point[1], c->point[2]};
  EXPECT_LT(std::sqrt(norm_squared(cp - p)), 0.1);
}

// Contact reports of real episodes: the scripted servo drives into the obstacle at speed, so its
// contacts are moving; every report is consistent with the rules (collision = moving +
// standstill, time from step and substep, depth <= 0). The standstill case is hand-built above.
TEST(EpisodeRulesV2, ContactReportsOfAServoingRobotAreMoving) {
  EvalOptions o;
  o.dataset = Dataset::k2d;
  o.seeds = 1;
  o.episodes = 60;
  const EvalReport r = evaluate([] { return std::make_unique<ScriptedController>(); }, o, model());
  int collisions = 0, moving = 0, between_steps = 0;
  for (const EpisodeResult& e : r.episodes) {
    EXPECT_EQ(e.has_contact, is_collision(e.outcome));
    if (!e.has_contact) continue;
    ++collisions;
    moving += e.contact.moving;
    between_steps += e.contact.substep < spec::kSubsteps;
    EXPECT_EQ(e.contact.step, e.steps);
    EXPECT_NEAR(e.contact.time,
                (e.steps - 1) * spec::kControlDt + e.contact.substep * spec::kPhysicsDt, 1e-12);
    EXPECT_LE(e.contact.depth, 0.0);
    EXPECT_EQ(e.contact.moving, e.contact.robot_speed > spec::kMovingContactSpeed);
  }
  std::printf("scripted 2d: %d collisions in 60, %d moving, %d between control steps\n", collisions,
              moving, between_steps);
  EXPECT_GT(collisions, 30);
  EXPECT_GT(moving, collisions * 3 / 4);
  EXPECT_GT(between_steps, collisions / 2);  // 4 of 5 substeps lie between control steps
  EXPECT_NEAR(r.collision.mean, r.collision_moving.mean + r.collision_standstill.mean, 1e-9);
}

TEST(EpisodeRules, BoundaryViolationIsFailure) {
  const double target[3] = {0.6, -0.4, 0.2};
  ReachEnv env(model(), quiet_options());
  env.reset(hand_built(kZero, target, kFar, 0.05));  // zero pose: arm stretched to x = -0.82
  const StepResult r = env.step_action(kZero);
  EXPECT_EQ(r.outcome, Outcome::kBoundary);
  EXPECT_TRUE(is_failure(r.outcome));
  EXPECT_NEAR(r.reward,
              std::pow(1 - ee_distance(env), 3) - RewardWeights().epsilon * (spec::kMaxSteps - 1),
              1e-9);
}

TEST(EpisodeRules, TimeoutAfterMaxStepsWithoutTerminalReward) {
  const double target[3] = {0.6, -0.4, 0.2};
  ReachEnv env(model(), quiet_options());
  env.reset(hand_built(spec::kStartPose, target, kFar, 0.05));
  StepResult r{0, Outcome::kRunning};
  double sum = 0;
  while (r.outcome == Outcome::kRunning) {
    r = env.step_action(kZero);
    sum += r.reward;
  }
  EXPECT_EQ(r.outcome, Outcome::kTimeout);
  EXPECT_EQ(env.steps(), spec::kMaxSteps);
  EXPECT_NEAR(r.reward, std::pow(1 - ee_distance(env), 3), 1e-12);
  EXPECT_NEAR(env.episode_return(), sum, 1e-9);
}

TEST(EpisodeRules, ReturnBoundIsTheBestEpisode) {
  const RewardWeights w;  // defaults: alpha 1, n 1, beta 1, gamma 100, delta 1, epsilon 1
  // Undiscounted, the best episode sits at the target for T - 1 steps and succeeds on the last:
  // T - 1 running steps of alpha, then alpha + beta * 0 + gamma.
  EXPECT_NEAR(max_discounted_return(w, 1.0), (spec::kMaxSteps - 1) * 1.0 + 1.0 + 100.0, 1e-9);
  // Discount 0: only the first step counts, and the best first step is a success.
  EXPECT_NEAR(max_discounted_return(w, 0.0), 1.0 + (spec::kMaxSteps - 1) + 100.0, 1e-9);
  // Discounted 0.99, an early success is best: bound near the step-1 success, above any later one.
  const double b = max_discounted_return(w, 0.99);
  EXPECT_GE(b, 1.0 + (spec::kMaxSteps - 1) + 100.0);
  EXPECT_LT(b, 1.0 + spec::kMaxSteps + 100.0);

  // A real episode's discounted return stays under the bound: the servo's reach without obstacle.
  ReachEnv env(model(), quiet_options());
  const double target[3] = {0.6, -0.4, 0.2};
  env.reset(hand_built(spec::kStartPose, target, kFar, 0.05));
  ScriptedController servo;
  double discounted = 0, weight = 1;
  StepResult r{0, Outcome::kRunning};
  while (r.outcome == Outcome::kRunning) {
    double qdot[ur5e::kNumJoints];
    servo.step(env.inputs(), qdot);
    r = env.step_velocity(qdot);
    discounted += weight * r.reward;
    weight *= 0.99;
  }
  EXPECT_EQ(r.outcome, Outcome::kSuccess);
  EXPECT_LT(discounted, b);
}

TEST(Scripted, ReachesEveryTargetWithoutObstacle) {
  EvalOptions o;
  o.dataset = Dataset::kCombined;
  o.seeds = 3;
  o.episodes = 100;
  o.env.obstacle = false;
  const EvalReport r = evaluate([] { return std::make_unique<ScriptedController>(); }, o, model());
  // Measured 100.0 % (300 / 300, mean 66 of 1500 steps) on AMD EPYC. A target the servo misses
  // is unreachable or beyond a boundary: a sampler or limiter bug. One in a hundred is left for
  // floating-point differences between CPUs and -march=native builds near a rule's edge.
  EXPECT_GE(r.success.mean, 99.0);
  std::printf("scripted without obstacle: %.1f%% success, mean length %.1f steps\n", r.success.mean,
              r.episode_length.mean);
}

TEST(Scripted, ReportsNoAvoidanceFloorWithObstacle) {
  EvalOptions o;
  o.seeds = 2;
  o.episodes = 50;
  const EvalReport r = evaluate([] { return std::make_unique<ScriptedController>(); }, o, model());
  std::printf("scripted with obstacle (combined): success %.1f, collision %.1f, failure %.1f\n",
              r.success.mean, r.collision.mean, r.failure.mean);
  EXPECT_NEAR(r.success.mean + r.collision.mean + r.failure.mean, 100.0, 1e-9);
  EXPECT_GT(r.collision.mean, 20.0);  // ignoring a fast obstacle that crosses the target must hurt
}

TEST(Evaluator, IdenticalForAnyThreadCount) {
  EvalOptions o;
  o.seeds = 2;
  o.episodes = 12;
  o.threads = 1;
  auto factory = [] { return std::make_unique<ScriptedController>(); };
  const EvalReport a = evaluate(factory, o, model());
  o.threads = 3;
  const EvalReport b = evaluate(factory, o, model());
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (size_t i = 0; i < a.episodes.size(); ++i) {
    EXPECT_EQ(a.episodes[i].outcome, b.episodes[i].outcome);
    EXPECT_EQ(a.episodes[i].steps, b.episodes[i].steps);
    EXPECT_EQ(a.episodes[i].min_clearance, b.episodes[i].min_clearance);
    EXPECT_EQ(a.episodes[i].episode_return, b.episodes[i].episode_return);
  }
}

TEST(Evaluator, RejectsBadOptions) {
  EvalOptions o;
  o.seeds = 0;
  auto factory = [] { return std::make_unique<ZeroController>(); };
  EXPECT_THROW(evaluate(factory, o, model()), std::invalid_argument);
  o.seeds = 1;
  o.episodes = -1;
  EXPECT_THROW(evaluate(factory, o, model()), std::invalid_argument);
}

TEST(Observation, PaperLayoutMatchesMujocoGeometry) {
  const mjModel* m = model()->model();
  mjData* d = mj_makeData(m);
  std::mt19937_64 gen(5);
  auto u = [&](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(gen() >> 11) * 0x1.0p-53);
  };
  double worst = 0;
  for (int n = 0; n < 500; ++n) {
    RawInputs in{};
    for (int j = 0; j < 6; ++j) {
      in.q[j] = static_cast<float>(u(-ur5e::kPi, ur5e::kPi));
      d->qpos[model()->joint_qpos(j)] = in.q[j];
    }
    for (int a = 0; a < 3; ++a) {
      in.target[a] = static_cast<float>(u(-0.5, 0.8));
      in.obstacle_centre[a] = static_cast<float>(u(-0.5, 0.8));
    }
    in.obstacle_radius = static_cast<float>(u(0.04, 0.08));
    mj_kinematics(m, d);
    ObsState state;
    obs_state_reset(&state);
    float obs[kPaperObsDim];
    FkResult<float> fk;
    build_observation(ObsLayout::kPaper, in, &state, obs, &fk);
    for (int j = 0; j < 6; ++j) EXPECT_EQ(obs[j], in.q[j]);
    const mjtNum* ee = d->site_xpos + 3 * model()->flange_site();
    for (int a = 0; a < 3; ++a)
      worst = std::fmax(worst, std::fabs(obs[6 + a] - (in.target[a] - ee[a])));
    for (int k = 0; k < 10; ++k) {
      const mjtNum* p = d->site_xpos + 3 * model()->reference_site(k);
      const double dist =
          std::sqrt((p[0] - in.obstacle_centre[0]) * (p[0] - in.obstacle_centre[0]) +
                    (p[1] - in.obstacle_centre[1]) * (p[1] - in.obstacle_centre[1]) +
                    (p[2] - in.obstacle_centre[2]) * (p[2] - in.obstacle_centre[2])) -
          in.obstacle_radius;
      worst = std::fmax(worst, std::fabs(obs[9 + k] - dist));
    }
    EXPECT_EQ(obs[19], in.obstacle_radius);
  }
  mj_deleteData(d);
  EXPECT_LT(worst, 1e-5);  // float kinematics vs MuJoCo's double
}

TEST(Observation, RichLayoutVelocityAndPreviousAction) {
  ObsState state;
  obs_state_reset(&state);
  RawInputs in = {};
  for (int j = 0; j < 6; ++j) in.q[j] = static_cast<float>(spec::kStartPose[j]);
  in.obstacle_radius = 0.05f;
  const float v[3] = {1.5f, -0.5f, 0.25f};
  float obs[kRichObsDim];
  FkResult<float> fk;
  const float action[6] = {0.1f, -0.2f, 0.3f, -0.4f, 0.5f, -0.6f};
  for (int step = 0; step < 20; ++step) {
    for (int a = 0; a < 3; ++a)
      in.obstacle_centre[a] = 0.3f + v[a] * (0.01f * static_cast<float>(step));
    build_observation(ObsLayout::kRich, in, &state, obs, &fk);
    obs_state_record_action(&state, action);
  }
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(obs[kPaperObsDim + 3 + a], v[a], 1e-3);
  for (int a = 0; a < 3; ++a)
    EXPECT_EQ(obs[kPaperObsDim + a], in.obstacle_centre[a] - fk.frame[6].p.x * (a == 0) -
                                         fk.frame[6].p.y * (a == 1) - fk.frame[6].p.z * (a == 2));
  for (int j = 0; j < 6; ++j) EXPECT_EQ(obs[kPaperObsDim + 6 + j], action[j]);
}

TEST(VecEnv, DeterministicForAnyThreadCount) {
  auto run = [](int threads) {
    ThreadPool pool(threads);
    VecEnvOptions o;
    o.num_envs = 4;
    o.seed = 7;
    o.layout = ObsLayout::kRich;
    VecEnv env(model(), o, &pool);
    std::vector<float> trace;
    std::vector<float> actions(4 * 6);
    for (int t = 0; t < 300; ++t) {
      for (size_t k = 0; k < actions.size(); ++k) actions[k] = std::sin(0.05f * t + k);
      env.step(actions.data());
      trace.insert(trace.end(), env.observations(), env.observations() + 4 * env.obs_dim());
      trace.insert(trace.end(), env.rewards(), env.rewards() + 4);
    }
    return trace;
  };
  const std::vector<float> a = run(1), b = run(2);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
}

}  // namespace
