// Bf16Matmul on oneDNN (bf16_matmul.hpp); without oneDNN (EVADE_HAVE_DNNL unset) every use
// is a clear error.
#include "sac/bf16_matmul.hpp"

#include <stdexcept>
#include <vector>

#ifdef EVADE_HAVE_DNNL
#include <omp.h>

#include <oneapi/dnnl/dnnl.hpp>
#endif

namespace evade::sac {

#ifdef EVADE_HAVE_DNNL

bool bf16_matmul_built() {
  return true;
}

bool cpu_has_native_bf16() {
  // oneDNN's ISA masks nest (a richer ISA contains every bit of a poorer one); AMX includes
  // avx512_core_bf16. DNNL_MAX_CPU_ISA in the environment lowers the answer, as it lowers the
  // kernels oneDNN picks.
  const auto isa = static_cast<unsigned>(dnnl::get_effective_cpu_isa());
  const auto bf16 = static_cast<unsigned>(dnnl::cpu_isa::avx512_core_bf16);
  return (isa & bf16) == bf16;
}

struct Bf16Matmul::Impl {
  using memory = dnnl::memory;
  struct Product {  // one shape and layout: its primitive and memory descriptors
    int m, n, k;
    bool ta, tb;
    dnnl::matmul prim;
    memory src, weights, dst;
    std::string kernel;
  };
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{engine};
  std::vector<Product> products;
  std::vector<uint16_t> a16, b16;  // the inputs rounded to bf16, in their own layouts
  std::string last_kernel;

  Product& product(int m, int n, int k, bool ta, bool tb) {
    for (Product& p : products)
      if (p.m == m && p.n == n && p.k == k && p.ta == ta && p.tb == tb) return p;
    // Column-major C [m x n] is row-major C^T [n x m] = op(B)^T op(A)^T: oneDNN's source is
    // op(B)^T [n x k], its weights op(A)^T [k x m]; an operand stored transposed is the same
    // buffer read with the other stride order (tag ba).
    using tag = memory::format_tag;
    using dt = memory::data_type;
    const memory::desc src({n, k}, dt::bf16, tb ? tag::ba : tag::ab);
    const memory::desc wei({k, m}, dt::bf16, ta ? tag::ba : tag::ab);
    const memory::desc dst({n, m}, dt::f32, tag::ab);
    const dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(src, wei, dst), engine);
    products.push_back(Product{m, n, k, ta, tb, dnnl::matmul(pd), memory(src, engine, nullptr),
                               memory(wei, engine, nullptr), memory(dst, engine, nullptr),
                               pd.impl_info_str()});
    return products.back();
  }
};

Bf16Matmul::Bf16Matmul() : impl_(std::make_unique<Impl>()) {
  // oneDNN has bf16 matmuls only on CPUs with AVX-512 (natively with AVX512-BF16 or AMX,
  // emulated on plain AVX-512): refuse here, when the trainer starts, not at its first update.
  try {
    impl_->product(1, 1, 1, false, false);
  } catch (const dnnl::error& e) {
    throw std::runtime_error(std::string("bf16 products: oneDNN has no bf16 matmul on this CPU "
                                         "(it needs AVX-512; use update_precision \"fp32\" or "
                                         "\"auto\"): ") +
                             e.what());
  }
}
Bf16Matmul::~Bf16Matmul() = default;

void Bf16Matmul::multiply(const float* a, bool transpose_a, const float* b, bool transpose_b, int m,
                          int n, int k, float* c) {
  Impl& s = *impl_;
  const size_t na = static_cast<size_t>(m) * static_cast<size_t>(k);
  const size_t nb = static_cast<size_t>(k) * static_cast<size_t>(n);
  if (s.a16.size() < na) s.a16.resize(na);
  if (s.b16.size() < nb) s.b16.resize(nb);
  for (size_t i = 0; i < na; ++i) s.a16[i] = float_to_bf16(a[i]);
  for (size_t i = 0; i < nb; ++i) s.b16[i] = float_to_bf16(b[i]);
  Impl::Product& p = s.product(m, n, k, transpose_a, transpose_b);
  p.src.set_data_handle(s.b16.data());
  p.weights.set_data_handle(s.a16.data());
  p.dst.set_data_handle(c);
  // One thread per product: the trainer's own pool runs the two critics side by side, and a
  // fixed thread count keeps the sums' order, so the bits, fixed.
  omp_set_num_threads(1);
  p.prim.execute(s.stream,
                 {{DNNL_ARG_SRC, p.src}, {DNNL_ARG_WEIGHTS, p.weights}, {DNNL_ARG_DST, p.dst}});
  s.stream.wait();
  s.last_kernel = p.kernel;
}

std::string Bf16Matmul::kernel() const {
  return impl_->last_kernel;
}

#else  // no oneDNN

bool bf16_matmul_built() {
  return false;
}
bool cpu_has_native_bf16() {
  return false;
}

struct Bf16Matmul::Impl {};

Bf16Matmul::Bf16Matmul() {
  throw std::runtime_error(
      "bf16 products need oneDNN: this build has none (install libdnnl-dev and rebuild)");
}
Bf16Matmul::~Bf16Matmul() = default;
void Bf16Matmul::multiply(const float*, bool, const float*, bool, int, int, int, float*) {}
std::string Bf16Matmul::kernel() const {
  return "";
}

#endif

}  // namespace evade::sac
