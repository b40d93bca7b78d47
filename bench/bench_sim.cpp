// MuJoCo benchmarks: one 100 Hz control step (5 physics substeps with gravity compensation).
#include <benchmark/benchmark.h>

#include <cmath>

#include "evade/runtime/benchmark_spec.hpp"
#include "sim/sim_state.hpp"

namespace {

void BM_MujocoControlStep(benchmark::State& state) {
  auto model = evade::SimModel::load();
  evade::SimState sim(model);
  sim.reset(evade::spec::kStartPose);
  double qdot[6];
  int step = 0;
  for (auto _ : state) {
    for (int j = 0; j < 6; ++j) qdot[j] = 0.5 * std::sin(0.01 * step + j);  // keep the arm moving
    sim.step_control(qdot);
    if (++step == 1500) {
      sim.reset(evade::spec::kStartPose);
      step = 0;
    }
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MujocoControlStep);

}  // namespace
