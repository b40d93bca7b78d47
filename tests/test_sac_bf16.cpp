// The SAC update's bf16 products (sac/bf16_matmul.hpp, update_precision "bf16"): the rounding,
// the three product forms against exact sums of the rounded inputs, fixed bits, and a whole
// update against the fp32 one (the config key and training: test_sac_training.cpp). They run on
// every CPU: where it has no native bf16, oneDNN emulates it (same rounding of the inputs, fp32
// sums).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "evade/runtime/float_bits.hpp"
#include "sac/bf16_matmul.hpp"
#include "sac/sac_agent.hpp"

namespace {

using namespace evade;
using namespace evade::sac;

TEST(Bf16, RoundsToNearestEven) {
  EXPECT_EQ(float_to_bf16(1.0f), 0x3f80);
  EXPECT_EQ(float_to_bf16(-2.0f), 0xc000);
  // Halfway cases go to the even neighbour: 1 + 2^-8 down to 1, 1 + 3 * 2^-8 up to 1 + 2^-6.
  EXPECT_EQ(float_to_bf16(float_from_bits(0x3f808000u)), 0x3f80);
  EXPECT_EQ(float_to_bf16(float_from_bits(0x3f818000u)), 0x3f82);
  EXPECT_EQ(float_to_bf16(float_from_bits(0x3f808001u)), 0x3f81);  // just above halfway: up
  EXPECT_EQ(float_to_bf16(float_from_bits(0x3f807fffu)), 0x3f80);  // just below: down
  EXPECT_EQ(float_to_bf16(float_from_bits(0x7f7fffffu)),
            0x7f80);  // the largest float overflows to inf
  EXPECT_EQ(float_to_bf16(INFINITY), 0x7f80);
  const uint16_t nan =
      float_to_bf16(float_from_bits(0x7f800001u));  // a NaN whose payload is low bits
  EXPECT_TRUE(std::isnan(bf16_to_float(nan))) << std::hex << nan;
  for (float x : {0.0f, -0.0f, 1.5f, -3.25f, std::ldexp(1.0f, -100),
                  65536.0f})  // representable: exact round trip
    EXPECT_EQ(float_bits(bf16_to_float(float_to_bf16(x))), float_bits(x)) << x;
}

std::vector<float> random_values(size_t n, Rng& rng) {
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(rng.normal());
  return v;
}

// op(x)(i, j) of a column-major matrix stored [rows x cols], transposed when t.
float at(const std::vector<float>& x, int rows_of_op, int cols_of_op, bool t, int i, int j) {
  return t ? x[static_cast<size_t>(i) * cols_of_op + j]
           : x[static_cast<size_t>(j) * rows_of_op + i];
}

// Each product of two bf16 values is exact in fp32 (8 x 8 significant bits), so the only error
// oneDNN may add to the exact sum of the rounded inputs' products is its fp32 summation:
// at most about k ulps of the sum of magnitudes. A product of the unrounded inputs, or a
// transposed operand, is off by orders of magnitude more.
TEST(Bf16Matmul, EveryFormIsTheExactSumOfTheRoundedInputsToFp32Rounding) {
  Rng rng(7);
  Bf16Matmul mm;
  struct Shape {
    int m, n, k;
  };
  for (const Shape s : {Shape{7, 5, 33}, Shape{64, 40, 20}, Shape{1, 256, 26}, Shape{26, 64, 256}})
    for (int form = 0; form < 3; ++form) {
      const bool ta = form == 2, tb = form == 1;  // a b, a b^T, a^T b: the forms Mlp uses
      const std::vector<float> a = random_values(static_cast<size_t>(s.m) * s.k, rng);
      const std::vector<float> b = random_values(static_cast<size_t>(s.k) * s.n, rng);
      std::vector<float> c(static_cast<size_t>(s.m) * s.n, NAN);
      mm.multiply(a.data(), ta, b.data(), tb, s.m, s.n, s.k, c.data());
      double worst = 0, error = 0, rounding = 0;
      for (int i = 0; i < s.m; ++i)
        for (int j = 0; j < s.n; ++j) {
          double exact = 0, magnitude = 0, unrounded = 0;
          for (int l = 0; l < s.k; ++l) {
            const float x = at(a, s.m, s.k, ta, i, l), y = at(b, s.k, s.n, tb, l, j);
            const double p = static_cast<double>(bf16_to_float(float_to_bf16(x))) *
                             static_cast<double>(bf16_to_float(float_to_bf16(y)));
            exact += p;
            magnitude += std::fabs(p);
            unrounded += static_cast<double>(x) * static_cast<double>(y);
          }
          const double got = c[static_cast<size_t>(j) * s.m + i];
          const double bound = static_cast<double>(s.k) * 6e-8 * magnitude + 1e-30;
          worst = std::fmax(worst, std::fabs(got - exact) / bound);
          error = std::fmax(error, std::fabs(got - exact));
          rounding = std::fmax(rounding, std::fabs(unrounded - exact));
        }
      EXPECT_LE(worst, 1.0) << "m " << s.m << " n " << s.n << " k " << s.k << " form " << form
                            << " kernel " << mm.kernel();
      // The test can tell: the inputs' rounding moves the sums far more than oneDNN's summation
      // error (~2^-9 against ~2^-24 relative).
      EXPECT_GT(rounding, 100.0 * error) << "m " << s.m << " n " << s.n << " k " << s.k;
    }
  EXPECT_FALSE(mm.kernel().empty());
}

TEST(Bf16Matmul, SameInputsGiveTheSameBitsInEveryInstance) {
  Rng rng(8);
  const int m = 256, n = 256, k = 512;
  const std::vector<float> a = random_values(static_cast<size_t>(m) * k, rng);
  const std::vector<float> b = random_values(static_cast<size_t>(k) * n, rng);
  std::vector<float> c1(static_cast<size_t>(m) * n), c2(c1.size()), c3(c1.size());
  Bf16Matmul one, two;
  one.multiply(a.data(), false, b.data(), false, m, n, k, c1.data());
  one.multiply(a.data(), false, b.data(), false, m, n, k, c2.data());  // the cached primitive
  two.multiply(a.data(), false, b.data(), false, m, n, k, c3.data());
  EXPECT_EQ(std::memcmp(c1.data(), c2.data(), c1.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(c1.data(), c3.data(), c1.size() * sizeof(float)), 0);
}

SacOptions small_options(bool bf16) {
  SacOptions o;
  o.obs_dim = 12;
  o.act_dim = 6;
  o.hidden = {64, 32};
  o.bf16_products = bf16;
  return o;
}

SacBatch<float> random_batch(int obs_dim, int act_dim, int n, Rng& rng) {
  SacBatch<float> b;
  b.obs = Mat<float>(obs_dim, n);
  b.next_obs = Mat<float>(obs_dim, n);
  b.act = Mat<float>(act_dim, n);
  b.reward = Vec<float>(n);
  b.done = Vec<float>::Zero(n);
  for (Eigen::Index i = 0; i < b.obs.size(); ++i) b.obs.data()[i] = float(rng.normal());
  for (Eigen::Index i = 0; i < b.next_obs.size(); ++i) b.next_obs.data()[i] = float(rng.normal());
  for (Eigen::Index i = 0; i < b.act.size(); ++i) b.act.data()[i] = float(rng.uniform(-1, 1));
  for (Eigen::Index i = 0; i < n; ++i) b.reward[i] = float(rng.normal());
  return b;
}

Mat<float> random_noise(int act_dim, int n, Rng& rng) {
  Mat<float> e(act_dim, n);
  for (Eigen::Index i = 0; i < e.size(); ++i) e.data()[i] = float(rng.normal());
  return e;
}

double relative_difference(const Mat<float>& x, const Mat<float>& y) {
  return static_cast<double>((x - y).norm() / y.norm());
}

// From the same networks and batch, the bf16 update's losses and gradients are the fp32
// update's to within bf16's rounding (8 significant bits: ~0.4 % per input, compounded through
// the layers), and it is not the fp32 update (the products did change). A transposed operand
// or a wrong layout would be off by ~100 %.
TEST(SacUpdate, Bf16ProductsGiveTheFp32UpdateToWithinTheirRounding) {
  Rng init(3), init_copy(3), data(4);
  SacAgent<float> fp32(small_options(false), init), bf16(small_options(true), init_copy);
  EXPECT_TRUE(bf16.q1.bf16() && bf16.q2_target.bf16() && bf16.actor_head.bf16());
  EXPECT_FALSE(fp32.q1.bf16());
  EXPECT_EQ(bf16.q1.layers[0].W, fp32.q1.layers[0].W);  // the same fp32 master weights
  const SacBatch<float> batch = random_batch(12, 6, 256, data);
  const Mat<float> e1 = random_noise(6, 256, data), e2 = random_noise(6, 256, data);
  const SacLosses lf = fp32.update(batch, e1, e2), lb = bf16.update(batch, e1, e2);
  EXPECT_NEAR(lb.critic, lf.critic, 0.02 * std::fabs(lf.critic));
  EXPECT_NEAR(lb.actor, lf.actor, 0.02 * std::fabs(lf.actor));
  EXPECT_NE(lb.critic, lf.critic);
  for (size_t l = 0; l < fp32.q1.layers.size(); ++l) {
    const double d = relative_difference(bf16.q1.layers[l].gW, fp32.q1.layers[l].gW);
    EXPECT_LT(d, 0.05) << "critic layer " << l;
    EXPECT_GT(d, 0.0) << "critic layer " << l;
  }
  // The actor's gradient comes through the critics' backward pass, after the critic step has
  // already moved them (Adam's first step is +-lr wherever a gradient's sign differs): measured
  // 5.8 % at its first layer, 2.3 % at the critics' (each a chain of rounded products).
  for (size_t l = 0; l < fp32.actor_latent.layers.size(); ++l)
    EXPECT_LT(relative_difference(bf16.actor_latent.layers[l].gW, fp32.actor_latent.layers[l].gW),
              0.1)
        << "actor layer " << l;
}

// Updates with the twin critics on two threads (each network its own products and scratch)
// give the bits of one thread, and a copied agent goes on exactly as the original.
TEST(SacUpdate, Bf16UpdatesAreTheSameBitsOnOneAndTwoThreads) {
  Rng init_a(5), init_b(5), data(6);
  SacAgent<float> serial(small_options(true), init_a), parallel(small_options(true), init_b);
  ThreadPool pool(2);
  parallel.set_pool(&pool);
  for (int step = 0; step < 4; ++step) {
    const SacBatch<float> batch = random_batch(12, 6, 64, data);
    const Mat<float> e1 = random_noise(6, 64, data), e2 = random_noise(6, 64, data);
    const SacLosses a = serial.update(batch, e1, e2), b = parallel.update(batch, e1, e2);
    EXPECT_EQ(a.critic, b.critic);
    EXPECT_EQ(a.actor, b.actor);
  }
  EXPECT_EQ(serial.q1.layers[1].W, parallel.q1.layers[1].W);
  EXPECT_EQ(serial.q2_target.layers[0].W, parallel.q2_target.layers[0].W);
  EXPECT_EQ(serial.actor_head.layers[0].W, parallel.actor_head.layers[0].W);
  SacAgent<float> copy = serial;
  EXPECT_TRUE(copy.q1.bf16());
  const SacBatch<float> batch = random_batch(12, 6, 64, data);
  const Mat<float> e1 = random_noise(6, 64, data), e2 = random_noise(6, 64, data);
  EXPECT_EQ(copy.update(batch, e1, e2).critic, serial.update(batch, e1, e2).critic);
}

TEST(SacUpdate, Bf16IsForFloatNetworksOnly) {
  Rng rng(1);
  SacOptions o = small_options(true);
  EXPECT_THROW((SacAgent<double>(o, rng)), std::invalid_argument);
}

}  // namespace
