// Policy inference benchmarks, batch 1, for the shipped model, all in one run:
//   BM_PolicyGenerated/strict  the generated, bit-exact policy() (models/policy.safetensors),
//                       the strict arithmetic (evade_shipped_policy)
//   BM_PolicyGenerated/fma  the same model generated with --arithmetic fma
//                       (evade_shipped_policy_fma; docs/arithmetic.md)
//   BM_PolicyGenerated/int8  the model quantized, models/policy_int8.safetensors: int8 weights
//                       with per-output scales, strict (evade_shipped_policy_int8)
//   BM_ControllerStep   the generated controller_step(): kinematics + observation + policy
//   BM_ControllerStepFiltered  the same generated with --safety-filter
//   (evade_shipped_policy_filtered):
//                       /0 on BM_ControllerStep's inputs, /1 on the golden approach sequence's
//                       steps 20..55 (the obstacle near the arm: constraint rows, the QP)
//   BM_PolicyEigen      plain Eigen, fixed-size matrices (Map of Matrix<float, kH0, kIn> etc.)
//   BM_PolicyNaive      naive dot-product loops over the row-major weights, std::tanh
//   BM_PolicyReference  the runtime's reference evaluator (runtime-size loops, same bits)
// Goals (issue 5): generated <= 1.0x Eigen, controller step <= 1.1x generated policy.
// scripts/bench_policy_ratios.py runs BM_PolicyGenerated/* and BM_PolicyEigen interleaved and
// pinned and prints the ratios.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "evade/codegen/prepared_policy.hpp"
#include "evade/model_file/policy_model.hpp"
#include "evade_shipped_policy.hpp"
#include "evade_shipped_policy_filtered.hpp"
#include "evade_shipped_policy_filtered_golden.hpp"
#include "evade_shipped_policy_fma.hpp"
#include "evade_shipped_policy_golden.hpp"
#include "evade_shipped_policy_int8.hpp"

namespace {

namespace shipped = evade_shipped_policy;
constexpr int kIn = shipped::kObsDim, kH0 = shipped::kHidden0, kH1 = shipped::kHidden1;
constexpr int kOut = shipped::kActDim;
static_assert(shipped::kNumHiddenLayers == 2,
              "the Eigen and naive baselines are written for two hidden layers");

const evade::PolicyModel& model() {
  static const evade::PolicyModel m = evade::read_policy_model(EVADE_BENCH_POLICY_MODEL);
  return m;
}

// The realistic golden observations (cases 1..3 come from the golden controller sequence).
const float* observation(int k) {
  static float obs[3][kIn];
  static bool ready = false;
  if (!ready) {
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < kIn; ++i)
        obs[c][i] = shipped::golden::float_of(shipped::golden::kPolicyObs[1 + c][i]);
    ready = true;
  }
  return obs[k % 3];
}

using GeneratedPolicyFn = void (*)(const float*, float*) noexcept;

void BM_PolicyGenerated(benchmark::State& state, GeneratedPolicyFn policy) {
  float action[kOut];
  int k = 0;
  for (auto _ : state) {
    policy(observation(k++), action);
    benchmark::DoNotOptimize(action);
  }
}
static_assert(evade_shipped_policy_fma::kArithmetic == evade::PolicyArithmetic::kFma &&
                  shipped::kArithmetic == evade::PolicyArithmetic::kStrict,
              "BM_PolicyGenerated/strict and /fma");
BENCHMARK_CAPTURE(BM_PolicyGenerated, strict, static_cast<GeneratedPolicyFn>(&shipped::policy));
BENCHMARK_CAPTURE(BM_PolicyGenerated, fma,
                  static_cast<GeneratedPolicyFn>(&evade_shipped_policy_fma::policy));
static_assert(evade_shipped_policy_int8::kInt8Weights &&
                  evade_shipped_policy_int8::kObsDim == kIn &&
                  evade_shipped_policy_int8::kHidden0 == kH0,
              "BM_PolicyGenerated/int8: the shipped model's shapes, int8 weights");
BENCHMARK_CAPTURE(BM_PolicyGenerated, int8,
                  static_cast<GeneratedPolicyFn>(&evade_shipped_policy_int8::policy));

void BM_ControllerStep(benchmark::State& state) {
  auto s = std::make_unique<shipped::State>();
  shipped::reset(s.get());
  float qdot[kOut];
  int k = 0;
  for (auto _ : state) {
    // The golden sequence's last step has a NaN joint angle (early exit): skip it.
    if (k == shipped::golden::kNumSteps - 1) k = 0;
    shipped::controller_step(shipped::golden::step_input(k++), s.get(), qdot);
    benchmark::DoNotOptimize(qdot);
  }
}
BENCHMARK(BM_ControllerStep);

void BM_ControllerStepFiltered(benchmark::State& state) {
  namespace filtered = evade_shipped_policy_filtered;
  auto s = std::make_unique<filtered::State>();
  filtered::reset(s.get());
  const bool approach = state.range(0) == 1;
  const int first = approach ? 20 : 0;
  const int end = approach ? 56 : filtered::golden::kNumSteps - 1;  // before the NaN steps
  float qdot[kOut];
  int k = first;
  for (auto _ : state) {
    if (k == end) k = first;
    evade::RawInputs in{};
    std::memcpy(&in,
                approach ? filtered::golden::kApproachInputs[k] : shipped::golden::kStepInputs[k],
                sizeof in);
    ++k;
    filtered::controller_step(in, s.get(), qdot);
    benchmark::DoNotOptimize(qdot);
  }
}
BENCHMARK(BM_ControllerStepFiltered)->Arg(0)->Arg(1);

// Eigen, fixed sizes: column-major W (Eigen's default, the axpy-friendly layout for W x).
struct EigenPolicy {
  using W0 = Eigen::Matrix<float, kH0, kIn>;
  using W1 = Eigen::Matrix<float, kH1, kH0>;
  using Wmu = Eigen::Matrix<float, kOut, kH1>;
  std::vector<float, Eigen::aligned_allocator<float>> w0, w1, wmu;  // column-major storage
  Eigen::Matrix<float, kH0, 1> b0;
  Eigen::Matrix<float, kH1, 1> b1;
  Eigen::Matrix<float, kOut, 1> bmu;

  static std::vector<float, Eigen::aligned_allocator<float>> column_major(
      const std::vector<float>& w, int rows, int cols) {
    std::vector<float, Eigen::aligned_allocator<float>> m(w.size());
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        m[static_cast<size_t>(c) * rows + r] = w[static_cast<size_t>(r) * cols + c];
    return m;
  }
  explicit EigenPolicy(const evade::PolicyModel& m)
      : w0(column_major(m.weights[0], kH0, kIn)),
        w1(column_major(m.weights[1], kH1, kH0)),
        wmu(column_major(m.mu_w, kOut, kH1)) {
    for (int j = 0; j < kH0; ++j) b0(j) = m.biases[0][j];
    for (int j = 0; j < kH1; ++j) b1(j) = m.biases[1][j];
    for (int j = 0; j < kOut; ++j) bmu(j) = m.mu_b[j];
  }
  void run(const float* obs, float* action) const {
    const Eigen::Map<const W0, Eigen::Aligned16> W0m(w0.data());
    const Eigen::Map<const W1, Eigen::Aligned16> W1m(w1.data());
    const Eigen::Map<const Wmu, Eigen::Aligned16> Wmum(wmu.data());
    const Eigen::Map<const Eigen::Matrix<float, kIn, 1>> x(obs);
    Eigen::Matrix<float, kH0, 1> h0;
    Eigen::Matrix<float, kH1, 1> h1;
    Eigen::Matrix<float, kOut, 1> mu;
    h0.noalias() = W0m * x;
    h0 = (h0 + b0).cwiseMax(0.0f);
    h1.noalias() = W1m * h0;
    h1 = (h1 + b1).cwiseMax(0.0f);
    mu.noalias() = Wmum * h1;
    Eigen::Map<Eigen::Matrix<float, kOut, 1>> a(action);
    a = (mu + bmu).array().tanh().matrix();
  }
};

void BM_PolicyEigen(benchmark::State& state) {
  const EigenPolicy policy(model());
  float action[kOut];
  int k = 0;
  for (auto _ : state) {
    policy.run(observation(k++), action);
    benchmark::DoNotOptimize(action);
  }
}
BENCHMARK(BM_PolicyEigen);

// Naive: one dot product per output over row-major W [out][in].
void naive_dense(const std::vector<float>& w, const std::vector<float>& b, int in, int out,
                 const float* x, float* y, bool relu) {
  for (int j = 0; j < out; ++j) {
    float acc = b[j];
    for (int i = 0; i < in; ++i) acc += w[static_cast<size_t>(j) * in + i] * x[i];
    y[j] = relu && acc < 0.0f ? 0.0f : acc;
  }
}

void BM_PolicyNaive(benchmark::State& state) {
  const evade::PolicyModel& m = model();
  std::vector<float> h0(kH0), h1(kH1), mu(kOut);
  float action[kOut];
  int k = 0;
  for (auto _ : state) {
    naive_dense(m.weights[0], m.biases[0], kIn, kH0, observation(k++), h0.data(), true);
    naive_dense(m.weights[1], m.biases[1], kH0, kH1, h0.data(), h1.data(), true);
    naive_dense(m.mu_w, m.mu_b, kH1, kOut, h1.data(), mu.data(), false);
    for (int j = 0; j < kOut; ++j) action[j] = std::tanh(mu[j]);
    benchmark::DoNotOptimize(action);
  }
}
BENCHMARK(BM_PolicyNaive);

void BM_PolicyReference(benchmark::State& state) {
  const evade::PreparedPolicy policy(model());
  std::vector<float> scratch(static_cast<size_t>(policy.scratch_floats()));
  float action[kOut];
  int k = 0;
  for (auto _ : state) {
    evade::policy_eval(policy.view(), observation(k++), action, scratch.data());
    benchmark::DoNotOptimize(action);
  }
}
BENCHMARK(BM_PolicyReference);

}  // namespace
