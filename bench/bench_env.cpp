// Environment throughput: control steps per second of one ReachEnv (observation building and
// collision checks included) and of the vectorised environment on 1 and 2 threads.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "sim/vec_env.hpp"

namespace {

using namespace evade;

void BM_EnvStep(benchmark::State& state) {
  auto model = SimModel::load();
  ReachEnv env(model, EnvOptions{});
  ObsState obs_state;
  uint64_t episode = 0;
  auto reset = [&] {
    Rng rng = episode_rng(1, episode++);
    env.reset(sample_episode(Dataset::kCombined, rng));
    obs_state_reset(&obs_state);
  };
  reset();
  float obs[kMaxObsDim];
  FkResult<float> fk;
  double action[6];
  int t = 0;
  for (auto _ : state) {
    for (int j = 0; j < 6; ++j) action[j] = 0.3 * std::sin(0.01 * t + j);
    ++t;
    env.step_action(action);
    build_observation(ObsLayout::kRich, env.inputs(), &obs_state, obs, &fk);
    benchmark::DoNotOptimize(obs);
    if (env.outcome() != Outcome::kRunning) reset();
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnvStep)->UseRealTime();

// One vector step of 10 environments on state.range(0) threads.
void BM_VecEnvStep(benchmark::State& state) {
  auto model = SimModel::load();
  ThreadPool pool(static_cast<int>(state.range(0)));
  VecEnvOptions o;
  o.num_envs = 10;
  VecEnv env(model, o, &pool);
  std::vector<float> actions(10 * 6);
  int t = 0;
  for (auto _ : state) {
    for (size_t k = 0; k < actions.size(); ++k) actions[k] = 0.3f * std::sin(0.01f * t + k);
    ++t;
    env.step(actions.data());
  }
  state.counters["env_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 10, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VecEnvStep)->Arg(1)->Arg(2)->UseRealTime();

}  // namespace
