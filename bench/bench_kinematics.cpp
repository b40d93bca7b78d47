// Kinematics benchmarks: FK of flange + 10 reference points (float, double), reference-point
// Jacobian, against a closed-form flange-only FK baseline measured in the same run.
#include <benchmark/benchmark.h>

#include <cmath>

#include "evade/runtime/kinematics.hpp"

namespace {

// Baseline: the usual hand-expanded UR closed form, flange position only (double, libm).
void flange_closed_form(const double q[6], double p[3]) {
  using evade::ur5e::kDh;
  const double d1 = kDh[0].d, a2 = kDh[1].a, a3 = kDh[2].a, d4 = kDh[3].d, d5 = kDh[4].d,
               d6 = kDh[5].d;
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]), c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double c5 = std::cos(q[4]), s5 = std::sin(q[4]);
  const double c23 = std::cos(q[1] + q[2]), s23 = std::sin(q[1] + q[2]);
  const double c234 = std::cos(q[1] + q[2] + q[3]), s234 = std::sin(q[1] + q[2] + q[3]);
  const double r = a2 * c2 + a3 * c23 + d5 * s234 - d6 * c234 * s5;  // radial in the arm plane
  const double lateral = d4 + d6 * c5;
  p[0] = c1 * r + s1 * lateral;
  p[1] = s1 * r - c1 * lateral;
  p[2] = d1 + a2 * s2 + a3 * s23 - d5 * c234 - d6 * s234 * s5;
}

template <class T>
void vary(T q[6], int i) {
  q[i % 6] += T(1e-3);
}

void BM_FkFlangeClosedForm(benchmark::State& state) {
  double q[6] = {2.54, -1.57, 1.57, -1.57, -1.57, 0.1};
  double p[3];
  int i = 0;
  for (auto _ : state) {
    vary(q, i++);
    flange_closed_form(q, p);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_FkFlangeClosedForm);

template <class T>
void BM_Fk(benchmark::State& state) {
  T q[6] = {T(2.54), T(-1.57), T(1.57), T(-1.57), T(-1.57), T(0.1)};
  evade::FkResult<T> fk;
  int i = 0;
  for (auto _ : state) {
    vary(q, i++);
    evade::forward_kinematics(q, &fk);
    benchmark::DoNotOptimize(fk);
  }
}
BENCHMARK_TEMPLATE(BM_Fk, float);
BENCHMARK_TEMPLATE(BM_Fk, double);

template <class T>
void BM_FkJacobian(benchmark::State& state) {
  T q[6] = {T(2.54), T(-1.57), T(1.57), T(-1.57), T(-1.57), T(0.1)};
  evade::FkResult<T> fk;
  evade::forward_kinematics(q, &fk);
  T J[3][6];
  int k = 0;
  for (auto _ : state) {
    evade::reference_point_jacobian(fk, k, J);
    k = (k + 1) % evade::ur5e::kNumReferencePoints;
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK_TEMPLATE(BM_FkJacobian, float);
BENCHMARK_TEMPLATE(BM_FkJacobian, double);

}  // namespace
