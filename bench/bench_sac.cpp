// One SAC gradient update (batch 256, obs 20, act 6, 512/256 networks, replay sampling included),
// as in the paper's set-up. Compare with bench/sac_update_torch.py run in the same session.
// BM_SacUpdateRoofline: only the update's matrix products, the same shapes, expression forms
// and counts, on Eigen: the fp32 limit of this CPU for the update (the ratio
// BM_SacUpdate/1 / BM_SacUpdateRoofline comes from one run; goal <= 1.3). BM_SacUpdateBf16: the
// update with bf16 products (sac/bf16_matmul.hpp).
#include <benchmark/benchmark.h>

#include <vector>

#include "sac/replay_buffer.hpp"
#include "sac/sac_agent.hpp"
#include "sac_update_gemms.hpp"

namespace {

using namespace evade;
using namespace evade::sac;

// state.range(0): threads (the twin critics run in parallel on 2; Eigen's GEMMs stay serial).
// bf16: the products with bf16 inputs on oneDNN (update_precision "bf16").
void sac_update(benchmark::State& state, bool bf16) {
  Eigen::setNbThreads(1);
  ThreadPool pool(static_cast<int>(state.range(0)));
  SacOptions o;  // obs 20, act 6, hidden 512/256
  o.bf16_products = bf16;
  Rng rng(1);
  SacAgent<float> agent(o, rng);
  agent.set_pool(&pool);
  ReplayBuffer buffer(100000, o.obs_dim, o.act_dim);
  std::vector<float> obs(o.obs_dim), next(o.obs_dim), act(o.act_dim);
  for (int k = 0; k < 100000; ++k) {
    for (float& v : obs) v = static_cast<float>(rng.normal());
    for (float& v : next) v = static_cast<float>(rng.normal());
    for (float& v : act) v = static_cast<float>(rng.uniform(-1, 1));
    buffer.add(obs.data(), act.data(), static_cast<float>(rng.normal()), next.data(), k % 97 == 0);
  }
  SacBatch<float> batch;
  Mat<float> e1(o.act_dim, 256), e2(o.act_dim, 256);
  for (auto _ : state) {
    buffer.sample(256, rng, &batch);
    for (Eigen::Index k = 0; k < e1.size(); ++k) e1.data()[k] = static_cast<float>(rng.normal());
    for (Eigen::Index k = 0; k < e2.size(); ++k) e2.data()[k] = static_cast<float>(rng.normal());
    benchmark::DoNotOptimize(agent.update(batch, e1, e2));
  }
  if (bf16) state.SetLabel(cpu_has_native_bf16() ? "bf16, native" : "bf16, emulated by oneDNN");
}
void BM_SacUpdate(benchmark::State& state) {
  sac_update(state, false);
}
BENCHMARK(BM_SacUpdate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same update with update_precision "bf16": against BM_SacUpdate in the same run, the bf16
// path's gain on this CPU (conversions of the fp32 weights and activations included).
void BM_SacUpdateBf16(benchmark::State& state) {
  if (!bf16_matmul_built()) {
    state.SkipWithError("built without oneDNN (libdnnl-dev)");
    return;
  }
  sac_update(state, true);
}
BENCHMARK(BM_SacUpdateBf16)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SacUpdateRoofline(benchmark::State& state) {
  Eigen::setNbThreads(1);
  const SacOptions o;
  const int b = 256;
  const std::vector<Gemm> gemms = sac_update_gemms(o, b);
  struct Operands {
    Mat<float> a, x, c;
  };
  std::vector<Operands> ops;
  Rng rng(1);
  auto random = [&](int r, int c) {
    Mat<float> m(r, c);
    for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = static_cast<float>(rng.normal());
    return m;
  };
  double flops = 0;
  for (const Gemm& g : gemms) {
    switch (g.form) {
      case Gemm::kAB:
        ops.push_back({random(g.m, g.k), random(g.k, g.n), Mat<float>(g.m, g.n)});
        break;
      case Gemm::kABt:
        ops.push_back({random(g.m, g.k), random(g.n, g.k), Mat<float>(g.m, g.n)});
        break;
      case Gemm::kAtB:
        ops.push_back({random(g.k, g.m), random(g.k, g.n), Mat<float>(g.m, g.n)});
        break;
    }
    flops += 2.0 * g.m * g.n * g.k;
  }
  for (auto _ : state) {
    for (size_t i = 0; i < gemms.size(); ++i) {
      Operands& p = ops[i];
      switch (gemms[i].form) {
        case Gemm::kAB:
          p.c.noalias() = p.a * p.x;
          break;
        case Gemm::kABt:
          p.c.noalias() = p.a * p.x.transpose();
          break;
        case Gemm::kAtB:
          p.c.noalias() = p.a.transpose() * p.x;
          break;
      }
      benchmark::DoNotOptimize(p.c.data());
    }
    benchmark::ClobberMemory();
  }
  state.counters["gemms"] = static_cast<double>(gemms.size());
  state.counters["GFLOP"] = flops * 1e-9;
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SacUpdateRoofline)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
