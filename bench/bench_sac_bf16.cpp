// BM_SacUpdateRooflineDnnl/0 and /1: the products of one SAC update (sac_update_gemms.hpp) as
// oneDNN matmuls, fp32 (/0) and bf16 inputs with fp32 results (/1), one thread. Beside
// BM_SacUpdateRoofline (the same products on Eigen, fp32) in one run, it says what a bf16 matmul
// path could gain on this CPU at most: the products only, without the conversions of fp32
// master weights and activations to bf16 that such a path adds, and without any check of
// learning quality. oneDNN picks its kernel by the CPU's features (avx512_core_bf16 on AVX512-BF16
// CPUs, AMX on Xeons that have it); the kernel name is printed as the benchmark's label.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <oneapi/dnnl/dnnl.hpp>
#include <string>
#include <vector>

#include "sac_update_gemms.hpp"

namespace {

using namespace evade::sac;
using dnnl::memory;

void BM_SacUpdateRooflineDnnl(benchmark::State& state) {
  omp_set_num_threads(1);  // oneDNN's OpenMP runtime: one thread, as the Eigen baseline
  const memory::data_type in = state.range(0) ? memory::data_type::bf16 : memory::data_type::f32;
  const SacOptions o;
  const std::vector<Gemm> gemms = sac_update_gemms(o, 256);
  dnnl::engine eng(dnnl::engine::kind::cpu, 0);
  dnnl::stream stream(eng);
  struct Op {
    dnnl::matmul prim;
    memory a, b, c;
  };
  std::vector<Op> ops;
  std::string impl;
  double flops = 0;
  for (const Gemm& g : gemms) {
    // Row-major [m x k] x [k x n]; a transposed operand is the same buffer read as "ba".
    using tag = memory::format_tag;
    const memory::desc a({g.m, g.k}, in, g.form == Gemm::kAtB ? tag::ba : tag::ab);
    const memory::desc b({g.k, g.n}, in, g.form == Gemm::kABt ? tag::ba : tag::ab);
    const memory::desc c({g.m, g.n}, memory::data_type::f32, tag::ab);
    const dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(a, b, c), eng);
    if (impl.empty()) impl = pd.impl_info_str();
    Op op{dnnl::matmul(pd), memory(a, eng), memory(b, eng), memory(c, eng)};
    // Finite inputs (the values do not change the time): 1.0 in both formats' bit patterns.
    auto fill = [](memory& m, memory::data_type dt) {
      const size_t bytes = m.get_desc().get_size();
      if (dt == memory::data_type::f32) {
        float* p = static_cast<float*>(m.get_data_handle());
        for (size_t i = 0; i < bytes / sizeof(float); ++i) p[i] = 1.0f;
      } else {
        uint16_t* p = static_cast<uint16_t*>(m.get_data_handle());
        for (size_t i = 0; i < bytes / sizeof(uint16_t); ++i) p[i] = 0x3f80;  // bf16 1.0
      }
    };
    fill(op.a, in);
    fill(op.b, in);
    ops.push_back(std::move(op));
    flops += 2.0 * g.m * g.n * g.k;
  }
  for (auto _ : state) {
    for (Op& op : ops)
      op.prim.execute(stream,
                      {{DNNL_ARG_SRC, op.a}, {DNNL_ARG_WEIGHTS, op.b}, {DNNL_ARG_DST, op.c}});
    stream.wait();
  }
  state.SetLabel(impl);
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SacUpdateRooflineDnnl)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
