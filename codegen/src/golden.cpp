// Golden inputs are drawn from SplitMix64 in double and rounded to float once, so they are the
// same on every platform; outputs come from the reference evaluator (strict FP, like all code that
// evaluates the canonical arithmetic).
#include "evade/runtime/strict_fp.hpp"
EVADE_STRICT_FP_FILE

#include "evade/codegen/golden.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "evade/runtime/splitmix64.hpp"

namespace evade {
namespace {

constexpr uint64_t kGoldenSeed = 0x65766164652d6731ull;  // "evade-g1"
constexpr int kUniformCases = 8;

std::vector<float> uniform_vector(SplitMix64& rng, int n, double lo, double hi) {
  std::vector<float> v(static_cast<size_t>(n));
  for (float& x : v) x = static_cast<float>(rng.uniform(lo, hi));
  return v;
}

}  // namespace

std::vector<RawInputs> golden_step_inputs() {
  SplitMix64 rng(kGoldenSeed ^ 0x5354455053ull);  // "STEPS"
  // Start near the benchmark's start pose, drift every joint slowly (as a servo would).
  double q[ur5e::kNumJoints], dq[ur5e::kNumJoints];
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    q[j] = spec::kStartPose[j] + rng.uniform(-0.1, 0.1);
    dq[j] = rng.uniform(-0.02, 0.02);
  }
  double target[3], centre[3], velocity[3];
  for (int a = 0; a < 3; ++a) {
    target[a] = rng.uniform(spec::kZoneLo[a], spec::kZoneHi[a]);
    centre[a] = rng.uniform(spec::kZoneLo[a], spec::kZoneHi[a]);
    velocity[a] = rng.uniform(-1.5, 1.5) * spec::kControlDt;  // m per step
  }
  const double radius = rng.uniform(spec::kObstacleRadiusMin, spec::kObstacleRadiusMax);
  // Obstacle stamps as a 30 Hz camera 40 ms late gives them: a new measurement every third step
  // (step 7's dropped: the last one is seen for six steps), ageing by 10 ms while it is held.
  std::vector<RawInputs> steps(kGoldenSteps);
  int capture_step = 0;
  for (int k = 0; k < kGoldenSteps; ++k) {
    RawInputs& in = steps[static_cast<size_t>(k)];
    for (int j = 0; j < ur5e::kNumJoints; ++j)
      in.q[j] = static_cast<float>(q[j] + k * dq[j] + rng.uniform(-0.002, 0.002));
    const bool arrives = k % 3 == 0 && k != 6;
    if (arrives) capture_step = k;
    for (int a = 0; a < 3; ++a) {
      in.target[a] = static_cast<float>(target[a]);
      const double noise = rng.uniform(-0.005, 0.005);
      in.obstacle_centre[a] = arrives || k == 0
                                  ? static_cast<float>(centre[a] + (k - 4) * velocity[a] + noise)
                                  : steps[static_cast<size_t>(k - 1)].obstacle_centre[a];
    }
    in.obstacle_radius = static_cast<float>(radius);
    in.obstacle_age = static_cast<float>(0.04 + (k - capture_step) * spec::kControlDt);
    in.obstacle_new = arrives ? 1u : 0u;
  }
  steps.back().q[2] = std::numeric_limits<float>::quiet_NaN();  // a failed sensor
  return steps;
}

namespace {

// The reference of a generated controller_step(): the policy, then (with a filter) the filter on
// its command, as FilterController does for `evade eval --controller policy+filter:`.
class ReferenceStep {
 public:
  ReferenceStep(const PreparedPolicy& policy, const SafetyFilterConfig* filter)
      : policy_(policy), filter_(filter), scratch_(static_cast<size_t>(policy.scratch_floats())) {
    obs_state_reset(&state_);
    if (filter_) safety_filter_reset(&filter_state_, *filter_);
  }

  // Returns the command; obs gets the observation, *flags the filter's flags (0 without one).
  std::vector<float> step(const RawInputs& in, std::vector<float>* obs, uint32_t* flags) {
    const PolicyView& view = policy_.view();
    obs->assign(static_cast<size_t>(view.obs_dim), 0.0f);
    std::vector<float> qdot(static_cast<size_t>(view.act_dim));
    FkResult<float> fk;
    policy_controller_step(view, in, &state_, obs->data(), &fk, scratch_.data(), qdot.data());
    *flags = 0;
    if (filter_) {
      SafetyFilterInputs fi;
      fi.raw = in;
      fi.qdot_nominal = qdot.data();
      const SafetyFilterOutput out = safety_filter_step(*filter_, &filter_state_, fi);
      for (int j = 0; j < view.act_dim; ++j) qdot[static_cast<size_t>(j)] = out.qdot[j];
      *flags = out.flags;
    }
    return qdot;
  }

 private:
  const PreparedPolicy& policy_;
  const SafetyFilterConfig* filter_;
  std::vector<float> scratch_;
  ObsState state_;
  SafetyFilterState filter_state_;
};

// A closed-loop sequence: the arm starts near the start pose and follows the reference's commands
// (q += qdot dt); a random unit direction for the obstacle's path, through the flange (`aim`).
class ClosedLoop {
 public:
  ClosedLoop(const PreparedPolicy& policy, const SafetyFilterConfig& filter, SplitMix64* rng)
      : ref_(policy, &filter) {
    for (int j = 0; j < ur5e::kNumJoints; ++j)
      q_[j] = static_cast<float>(spec::kStartPose[j] + rng->uniform(-0.05, 0.05));
    FkResult<float> fk;
    forward_kinematics(q_, &fk);
    const Vec3<float> aim = fk.points[ur5e::kNumReferencePoints - 1];
    aim_[0] = aim.x;
    aim_[1] = aim.y;
    aim_[2] = aim.z;
    double len = 0.0;
    for (double& d : dir_) {
      d = rng->uniform(-1.0, 1.0);
      len += d * d;
    }
    len_ = std::sqrt(len);
  }
  // The point `s` m from the flange along the direction.
  double along(int a, double s) const { return aim_[a] + s * dir_[a] / len_; }

  // One cycle with these target and obstacle inputs (the joints are the loop's): recorded.
  void step(RawInputs in, std::vector<RawInputs>* inputs, std::vector<std::vector<float>>* qdots,
            std::vector<uint32_t>* flags) {
    for (int j = 0; j < ur5e::kNumJoints; ++j) in.q[j] = q_[j];
    std::vector<float> obs;
    uint32_t f = 0;
    const std::vector<float> qdot = ref_.step(in, &obs, &f);
    inputs->push_back(in);
    qdots->push_back(qdot);
    flags->push_back(f);
    for (int j = 0; j < ur5e::kNumJoints; ++j)
      q_[j] = q_[j] + qdot[static_cast<size_t>(j)] * static_cast<float>(spec::kControlDt);
  }

 private:
  ReferenceStep ref_;
  float q_[ur5e::kNumJoints];
  double aim_[3], dir_[3], len_;
};

// The approach sequence: start 0.5 m from the flange, fly through it at 1.5 m/s.
void add_approach_sequence(const PreparedPolicy& policy, const SafetyFilterConfig& filter,
                           GoldenSet* g) {
  SplitMix64 rng(kGoldenSeed ^ 0x415050524f4143ull);  // "APPROAC"
  ClosedLoop loop(policy, filter, &rng);
  double target[3];
  for (int a = 0; a < 3; ++a) target[a] = rng.uniform(spec::kZoneLo[a], spec::kZoneHi[a]);
  for (int k = 0; k < kGoldenApproachSteps; ++k) {
    RawInputs in{};
    const double s = 0.5 - 1.5 * spec::kControlDt * k;  // distance along dir [m]
    for (int a = 0; a < 3; ++a) {
      in.target[a] = static_cast<float>(target[a]);
      in.obstacle_centre[a] = static_cast<float>(loop.along(a, s) + rng.uniform(-0.002, 0.002));
    }
    in.obstacle_radius = static_cast<float>(spec::kObstacleRadiusMax);
    in.obstacle_new = 1u;  // ideal perception: a fresh measurement every cycle, age 0
    if (k == 56) in.obstacle_centre[1] = std::numeric_limits<float>::quiet_NaN();
    loop.step(in, &g->approach_inputs, &g->approach_qdot, &g->approach_filter_flags);
  }
}

// The sweep sequence: the target 0.1 m beyond the flange, the obstacle to and fro at 1.2 m/s
// along a segment of half-length 0.2 m centred on it.
void add_sweep_sequence(const PreparedPolicy& policy, const SafetyFilterConfig& filter,
                        GoldenSet* g) {
  SplitMix64 rng(kGoldenSeed ^ 0x5357454550ull);  // "SWEEP"
  ClosedLoop loop(policy, filter, &rng);
  const double half = 0.2, speed = 1.2;  // [m], [m/s]
  for (int k = 0; k < kGoldenSweepSteps; ++k) {
    RawInputs in{};
    // From +half toward -half and back, about the target (0.1 m beyond the flange).
    const double travel = std::fmod(speed * spec::kControlDt * k, 4.0 * half);
    const double u = travel < 2.0 * half ? half - travel : travel - 3.0 * half;
    for (int a = 0; a < 3; ++a) {
      in.target[a] = static_cast<float>(loop.along(a, -0.1));
      in.obstacle_centre[a] =
          static_cast<float>(loop.along(a, -0.1 - u) + rng.uniform(-0.002, 0.002));
    }
    in.obstacle_radius = static_cast<float>(spec::kObstacleRadiusMax);
    in.obstacle_new = 1u;
    loop.step(in, &g->sweep_inputs, &g->sweep_qdot, &g->sweep_filter_flags);
  }
}

}  // namespace

GoldenSet make_golden_set(const PreparedPolicy& policy, const SafetyFilterConfig* filter) {
  const PolicyView& view = policy.view();
  const int n = view.obs_dim;
  GoldenSet g;
  g.has_filter = filter != nullptr;

  // Controller steps first: their observations are realistic network inputs.
  g.step_inputs = golden_step_inputs();
  std::vector<std::vector<float>> realistic;
  std::vector<float> scratch(static_cast<size_t>(policy.scratch_floats()));
  ReferenceStep ref(policy, filter);
  for (size_t k = 0; k < g.step_inputs.size(); ++k) {
    std::vector<float> obs;
    uint32_t flags = 0;
    g.step_qdot.push_back(ref.step(g.step_inputs[k], &obs, &flags));
    if (filter) g.step_filter_flags.push_back(flags);
    if (k % 10 == 9) realistic.push_back(obs);
  }
  if (filter) add_approach_sequence(policy, *filter, &g);
  if (filter && filter->planner == 1) add_sweep_sequence(policy, *filter, &g);

  SplitMix64 rng(kGoldenSeed);
  std::vector<std::vector<float>>& cases = g.policy_obs;
  cases.push_back(std::vector<float>(static_cast<size_t>(n), 0.0f));
  for (size_t k = 0; k + 1 < realistic.size(); ++k) cases.push_back(realistic[k]);
  for (int k = 0; k < kUniformCases; ++k) cases.push_back(uniform_vector(rng, n, -1.0, 1.0));
  for (int k = 0; k < kUniformCases; ++k) cases.push_back(uniform_vector(rng, n, -4.0, 4.0));
  std::vector<float> large = uniform_vector(rng, n, -1.0, 1.0);
  for (float& x : large) x = x < 0.0f ? -1000.0f : 1000.0f;
  cases.push_back(large);
  std::vector<float> tiny(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    tiny[static_cast<size_t>(i)] = i % 3 == 0 ? -0.0f : (i % 3 == 1 ? 1e-30f : -1e-41f);
  cases.push_back(tiny);
  std::vector<float> with_nan = uniform_vector(rng, n, -1.0, 1.0);
  with_nan[static_cast<size_t>(n / 2)] = std::numeric_limits<float>::quiet_NaN();
  cases.push_back(with_nan);

  for (const std::vector<float>& obs : cases) {
    std::vector<float> action(static_cast<size_t>(view.act_dim));
    policy_eval(view, obs.data(), action.data(), scratch.data());
    g.policy_action.push_back(action);
  }
  return g;
}

}  // namespace evade
