// APF fallback and safety supervisor benchmarks: one APF evaluation (float as on the robot,
// double as on the host) and one supervisor cycle on each of its paths, against the forward
// kinematics they contain (BM_Fk<float> in bench_kinematics.cpp, same run) as the baseline.
#include <benchmark/benchmark.h>

#include "evade/runtime/apf.hpp"
#include "evade/runtime/supervisor.hpp"

namespace {

using namespace evade;

// An obstacle 0.12 m from the flange region, so every reference point's repulsion is computed.
template <class T>
struct ApfScene {
  T q[ur5e::kNumJoints] = {T(2.54), T(-1.57), T(1.57), T(-1.57), T(-1.57), T(0.1)};
  T target[3] = {T(0.6), T(-0.35), T(0.3)};
  T centre[3] = {T(0.5), T(-0.2), T(0.4)};
  T radius = T(0.06);
  T velocity[3] = {T(0.0), T(1.2), T(0.0)};
};

template <class T>
void BM_ApfJointVelocity(benchmark::State& state) {
  const ApfParams<T> p = apf_hand_picked_params<T>();
  ApfScene<T> s;
  T qdot[ur5e::kNumJoints];
  int i = 0;
  for (auto _ : state) {
    s.q[i++ % ur5e::kNumJoints] += T(1e-4);  // defeat caching of a constant input
    apf_joint_velocity(p, s.q, s.target, s.centre, s.radius, s.velocity, qdot);
    benchmark::DoNotOptimize(qdot);
  }
}
BENCHMARK_TEMPLATE(BM_ApfJointVelocity, float);
BENCHMARK_TEMPLATE(BM_ApfJointVelocity, double);

// Arg 0: the policy's command is accepted (input checks, limits, clearance rule);
// arg 1: no policy command, the APF runs; arg 2: a stale obstacle, controlled stop.
void BM_SupervisorStep(benchmark::State& state) {
  SupervisorConfig cfg;
  cfg.apf = apf_hand_picked_params<float>();
  cfg.apf_clearance = 0.05f;
  SupervisorState st;
  supervisor_reset(&st, cfg);
  const ApfScene<float> scene;
  SupervisorInputs in;
  for (int j = 0; j < ur5e::kNumJoints; ++j) in.raw.q[j] = scene.q[j];
  for (int a = 0; a < 3; ++a) {
    in.raw.target[a] = scene.target[a];
    in.raw.obstacle_centre[a] = scene.centre[a] + 0.2f;  // clear of the 0.05 m threshold
  }
  in.raw.obstacle_radius = scene.radius;
  const float policy_qdot[ur5e::kNumJoints] = {0.1f, -0.2f, 0.3f, 0.0f, 0.1f, 0.0f};
  in.policy_qdot = state.range(0) == 1 ? nullptr : policy_qdot;
  uint32_t now = 100000;
  for (auto _ : state) {
    now += 10000;
    in.now_us = now;
    in.joint_stamp_us = now;
    in.obstacle_stamp_us = state.range(0) == 2 ? 0 : now;
    const SupervisorOutput out = supervisor_step(cfg, &st, in);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_SupervisorStep)->Arg(0)->Arg(1)->Arg(2);

}  // namespace
