// BM_SafetyFilter: one safety_filter_step() (runtime/safety_filter.hpp) with the obstacle near
// the arm and the nominal command driving into it, so every cycle builds 1-3 constraint rows and
// runs the Hildreth solve (counters: rows, acted). Arg = case: 0 forearm (1 row), 1 wrist
// (2-3 rows), 2 elbow and forearm. BM_SafetyFilterFar: obstacle far away (pass-through), the
// floor of the cost (kinematics + capsule distances). Goal (issue 14): <= 2 us per cycle.
// BM_SafetyFilterPlanning: the planning mode with models/safety_filter_planning.json after 45
// cycles of an obstacle circling at 12 rad/s (the harmonic forecast's full window); Arg 0: the
// circle sweeps through the forearm, so the held plan fails and every backup plan is simulated
// (the worst case); Arg 1: the circle 1 m away (forecast + the held plan's rollout only). Both
// at an arrival that runs the forecast's rate grid (the shipped file's forecast_grid_every 1:
// every arrival); Arg 2: as 1 at a warm-started arrival (forecast_grid_every > 1: the golden
// section around the previous arrival's rate only).
#include <benchmark/benchmark.h>

#include <cmath>

#include "evade/codegen/safety_filter_params.hpp"
#include "evade/runtime/safety_filter.hpp"

namespace {

using evade::SafetyFilterConfig;
using evade::SafetyFilterInputs;
using evade::SafetyFilterOutput;
using evade::SafetyFilterState;
constexpr int kJ = evade::ur5e::kNumJoints;
const float kHome[kJ] = {2.54f, -1.57f, 1.57f, -1.57f, -1.57f, 0.0f};

struct Case {
  SafetyFilterState state;  // after 8 cycles of an obstacle approaching at 1 m/s
  SafetyFilterInputs in;
  float nominal[kJ];
};

// The obstacle 3 cm off capsule `capsule`'s surface at fraction `t` along it, approaching along
// the surface normal (-z side) at 1 m/s; the nominal command moves the arm toward it.
Case make_case(int capsule, float t, float radius) {
  Case c;
  SafetyFilterConfig cfg;
  evade::safety_filter_reset(&c.state, cfg);
  evade::Frame<float> frame[evade::ur5e::kNumLinks];
  evade::link_frames(kHome, frame);
  const evade::Segment<float> seg = evade::capsule_segment(frame, capsule);
  const evade::Vec3<float> p = seg.a + t * (seg.b - seg.a);
  const float gap = static_cast<float>(evade::ur5e::kCapsules[capsule].radius) + radius + 0.03f;
  for (int j = 0; j < kJ; ++j) {
    c.in.raw.q[j] = kHome[j];
    c.nominal[j] = (j % 2 ? -0.8f : 0.8f);
  }
  c.in.raw.target[0] = 0.5f, c.in.raw.target[1] = -0.3f, c.in.raw.target[2] = 0.3f;
  c.in.raw.obstacle_radius = radius;
  c.in.raw.obstacle_age = 0.0f;  // ideal perception: fresh every cycle
  c.in.raw.obstacle_new = 1;
  c.in.qdot_nominal = c.nominal;
  for (int i = 0; i < 8; ++i) {
    const float back = 0.01f * static_cast<float>(7 - i);  // 1 m/s
    c.in.raw.obstacle_centre[0] = p.x;
    c.in.raw.obstacle_centre[1] = p.y;
    c.in.raw.obstacle_centre[2] = p.z - gap - back;
    for (int j = 0; j < kJ; ++j) c.state.velocity[j] = c.nominal[j];
    evade::safety_filter_step(cfg, &c.state, c.in);
  }
  for (int j = 0; j < kJ; ++j) c.state.velocity[j] = c.nominal[j];
  return c;
}

void run(benchmark::State& bs, const Case& c,
         const SafetyFilterConfig& cfg = SafetyFilterConfig{}) {
  SafetyFilterState st = c.state;
  long long rows = 0, acted = 0, n = 0;
  for (auto _ : bs) {
    st = c.state;  // the same cycle again (a struct copy, ~1.5 KB)
    const SafetyFilterOutput out = evade::safety_filter_step(cfg, &st, c.in);
    benchmark::DoNotOptimize(out);
    rows += out.active_constraints;
    acted += out.acted;
    ++n;
  }
  bs.counters["rows"] = n ? static_cast<double>(rows) / static_cast<double>(n) : 0.0;
  bs.counters["acted"] = n ? static_cast<double>(acted) / static_cast<double>(n) : 0.0;
}

void BM_SafetyFilter(benchmark::State& bs) {
  static const Case cases[3] = {make_case(4, 0.5f, 0.06f), make_case(6, 0.5f, 0.08f),
                                make_case(3, 0.5f, 0.08f)};
  run(bs, cases[bs.range(0)]);
}
BENCHMARK(BM_SafetyFilter)->Arg(0)->Arg(1)->Arg(2);

void BM_SafetyFilterFar(benchmark::State& bs) {
  Case c = make_case(4, 0.5f, 0.06f);
  c.in.raw.obstacle_centre[0] = c.in.raw.obstacle_centre[1] = c.in.raw.obstacle_centre[2] = 5.0f;
  run(bs, c);
}
BENCHMARK(BM_SafetyFilterFar);

const SafetyFilterConfig& planning_config() {
  static const SafetyFilterConfig cfg =
      evade::load_safety_filter_param_file(EVADE_BENCH_PLANNING_PARAMS);
  return cfg;
}

// 45 cycles of an obstacle on a circle (radius 0.15 m, 12 rad/s, in the x-z plane) centred
// `offset` metres from the forearm's middle along -z, the nominal command held.
Case make_planning_case(float offset, bool warm) {
  const SafetyFilterConfig& cfg = planning_config();
  Case c;
  evade::safety_filter_reset(&c.state, cfg);
  evade::Frame<float> frame[evade::ur5e::kNumLinks];
  evade::link_frames(kHome, frame);
  const evade::Segment<float> seg = evade::capsule_segment(frame, 4);
  const evade::Vec3<float> mid = 0.5f * (seg.a + seg.b);
  for (int j = 0; j < kJ; ++j) {
    c.in.raw.q[j] = kHome[j];
    c.nominal[j] = (j % 2 ? -0.3f : 0.3f);
  }
  c.in.raw.target[0] = 0.5f, c.in.raw.target[1] = -0.3f, c.in.raw.target[2] = 0.3f;
  c.in.raw.obstacle_radius = 0.06f;
  c.in.raw.obstacle_age = 0.0f;  // ideal perception: fresh every cycle
  c.in.raw.obstacle_new = 1;
  c.in.qdot_nominal = c.nominal;
  for (int i = 0; i < 45; ++i) {
    const float a = 12.0f * 0.01f * static_cast<float>(i - 44);
    c.in.raw.obstacle_centre[0] = mid.x + 0.15f * std::cos(a);
    c.in.raw.obstacle_centre[1] = mid.y;
    c.in.raw.obstacle_centre[2] = (mid.z - offset) + 0.15f * std::sin(a);
    for (int j = 0; j < kJ; ++j) c.state.velocity[j] = c.nominal[j];
    if (i < 44) evade::safety_filter_step(cfg, &c.state, c.in);
  }
  for (int j = 0; j < kJ; ++j) c.state.velocity[j] = c.nominal[j];
  c.state.forecast.warm_arrivals = warm ? 1 : 0;  // the 44th arrival's harmonic is the warm rate
  return c;
}

void BM_SafetyFilterPlanning(benchmark::State& bs) {
  static const Case cases[3] = {make_planning_case(0.15f, false), make_planning_case(1.0f, false),
                                make_planning_case(1.0f, true)};
  run(bs, cases[bs.range(0)], planning_config());
}
BENCHMARK(BM_SafetyFilterPlanning)->Arg(0)->Arg(1)->Arg(2);

}  // namespace
