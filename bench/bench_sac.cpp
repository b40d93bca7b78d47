// One SAC gradient update (batch 256, obs 20, act 6, 512/256 networks, replay sampling included),
// as in the paper's set-up. Compare with bench/sac_update_torch.py run in the same session.
#include <benchmark/benchmark.h>

#include "sac/replay_buffer.hpp"
#include "sac/sac_agent.hpp"

namespace {

using namespace evade;
using namespace evade::sac;

// state.range(0): threads (the twin critics run in parallel on 2; Eigen's GEMMs stay serial).
void BM_SacUpdate(benchmark::State& state) {
  Eigen::setNbThreads(1);
  ThreadPool pool(static_cast<int>(state.range(0)));
  SacOptions o;  // obs 20, act 6, hidden 512/256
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
}
BENCHMARK(BM_SacUpdate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
