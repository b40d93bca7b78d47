// The `fma` arithmetic (docs/arithmetic.md): the software fused multiply-add is correctly rounded
// (bit for bit the C library's std::fma, which glibc rounds correctly), the instruction path gives
// the same bits, and the dense kernels in `fma` round every step once, in the same order in
// every layout, panel width and implementation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "evade/runtime/fused_multiply_add.hpp"
#include "evade/runtime/policy_kernels.hpp"

namespace {

uint32_t bits(float v) {
  uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

float from_bits(uint32_t u) {
  float v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

// Bits equal, or both NaN (the payload of a NaN result is not part of the contract).
bool same(float a, float b) {
  return bits(a) == bits(b) || (std::isnan(a) && std::isnan(b));
}

// newlib's fmaf: double arithmetic, rounded twice (to double, then to float). Not correct.
float double_rounded_fma(float a, float b, float c) {
  return static_cast<float>(static_cast<double>(a) * static_cast<double>(b) +
                            static_cast<double>(c));
}

// Triples of five kinds, 'count' of each: random bit patterns (NaN, Inf, subnormals included);
// cancellation (c close to -a b); exact products on a float midpoint plus a tiny c (where
// rounding twice fails); products and sums in the subnormal range; moderate random values.
std::vector<float> hard_triples(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<uint32_t> word;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-40, 40);
  std::vector<float> t;
  for (int k = 0; k < count; ++k) {
    t.insert(t.end(), {from_bits(word(rng)), from_bits(word(rng)), from_bits(word(rng))});

    const float a = static_cast<float>(std::ldexp(unit(rng), exponent(rng)));
    const float b = static_cast<float>(std::ldexp(unit(rng), exponent(rng)));
    const float ab = a * b;
    const float c = -ab * static_cast<float>(1.0 + std::ldexp(unit(rng), -20));
    t.insert(t.end(), {a, b, c});

    // 13-bit odd times 12-bit odd significands: a 24- or 25-bit exact product, often a float
    // midpoint; c a few ulps of the product far below it, either sign.
    const int m1 = static_cast<int>(word(rng) % 4096u) * 2 + 4097;
    const int m2 = static_cast<int>(word(rng) % 2048u) * 2 + 2049;
    const int e1 = exponent(rng) / 4, e2 = exponent(rng) / 4;
    const float a3 = static_cast<float>(std::ldexp(m1, e1));
    const float b3 = static_cast<float>(std::ldexp(m2, e2));
    const float c3 = static_cast<float>(std::ldexp(word(rng) % 2u ? 1.0 : -1.0, e1 + e2 - 40));
    t.insert(t.end(), {a3, b3, c3});

    t.insert(t.end(), {static_cast<float>(std::ldexp(unit(rng), -70)),
                       static_cast<float>(std::ldexp(unit(rng), -70)),
                       static_cast<float>(std::ldexp(unit(rng), -126 - (k % 24)))});

    t.insert(t.end(), {static_cast<float>(unit(rng)), static_cast<float>(unit(rng)),
                       static_cast<float>(unit(rng))});
  }
  return t;
}

TEST(FusedMultiplyAdd, SoftwareIsCorrectlyRounded) {
  const std::vector<float> t = hard_triples(200000, 1);
  long mismatches = 0, double_rounding_wrong = 0;
  for (size_t k = 0; k < t.size(); k += 3) {
    const float expected = std::fma(t[k], t[k + 1], t[k + 2]);
    const float got = evade::policy_fmaf_software(t[k], t[k + 1], t[k + 2]);
    if (!same(got, expected)) {
      if (++mismatches <= 5)
        ADD_FAILURE() << std::hexfloat << "fma(" << t[k] << ", " << t[k + 1] << ", " << t[k + 2]
                      << ") = " << got << ", expected " << expected;
    }
    double_rounding_wrong += !same(double_rounded_fma(t[k], t[k + 1], t[k + 2]), expected);
  }
  EXPECT_EQ(mismatches, 0);
  // The cases are hard enough that rounding twice (newlib's fmaf) gets some wrong.
  EXPECT_GT(double_rounding_wrong, 100) << "the midpoint cases no longer test anything";
  std::printf("software fma: %zu triples bit-identical to std::fma; double rounding wrong on %ld\n",
              t.size() / 3, double_rounding_wrong);
}

TEST(FusedMultiplyAdd, SpecialValues) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float max = std::numeric_limits<float>::max();
  const float cases[][3] = {{inf, 0.0f, 1.0f},
                            {inf, 1.0f, -inf},
                            {2.0f, 3.0f, inf},
                            {nan, 1.0f, 1.0f},
                            {1.0f, 1.0f, nan},
                            {max, 2.0f, -max},
                            {max, 2.0f, 0.0f},
                            {-0.0f, 1.0f, -0.0f},
                            {0.0f, -1.0f, 0.0f},
                            {1.0f, -1.0f, 1.0f},
                            {0x1p-149f, 0.5f, 0.0f},
                            {0x1p-149f, 0x1p-149f, -0.0f},
                            {1.0f + 0x1p-12f, 1.0f + 0x1p-12f, -(1.0f + 0x1p-11f)}};
  for (const auto& c : cases) {
    const float expected = std::fma(c[0], c[1], c[2]);
    EXPECT_TRUE(same(evade::policy_fmaf_software(c[0], c[1], c[2]), expected))
        << std::hexfloat << c[0] << " " << c[1] << " " << c[2];
    EXPECT_TRUE(same(evade::policy_fmaf(c[0], c[1], c[2]), expected));
  }
  // The one rounding: (1 + 2^-12)^2 - (1 + 2^-11) is exactly 2^-24.
  EXPECT_EQ(evade::policy_fmaf_software(1.0f + 0x1p-12f, 1.0f + 0x1p-12f, -(1.0f + 0x1p-11f)),
            0x1p-24f);
}

TEST(FusedMultiplyAdd, TargetPathEqualsSoftware) {
  const std::vector<float> t = hard_triples(20000, 2);
  long mismatches = 0;
  for (size_t k = 0; k < t.size(); k += 3)
    mismatches += !same(evade::policy_fmaf(t[k], t[k + 1], t[k + 2]),
                        evade::policy_fmaf_software(t[k], t[k + 1], t[k + 2]));
  EXPECT_EQ(mismatches, 0);
  std::printf("policy_fmaf on this build: %s\n",
              EVADE_FMA_HARDWARE ? "the fma instruction"
                                 : (EVADE_FMA_X86_DISPATCH ? "software (kernels dispatch at run "
                                                             "time)"
                                                           : "software"));
}

TEST(FusedMultiplyAdd, Names) {
  evade::PolicyArithmetic a = evade::PolicyArithmetic::kStrict;
  EXPECT_TRUE(evade::find_policy_arithmetic("fma", &a));
  EXPECT_EQ(a, evade::PolicyArithmetic::kFma);
  EXPECT_TRUE(evade::find_policy_arithmetic("strict", &a));
  EXPECT_EQ(a, evade::PolicyArithmetic::kStrict);
  for (const char* bad : {"", "fm", "fmaa", "FMA", "strict "})
    EXPECT_FALSE(evade::find_policy_arithmetic(bad, &a)) << bad;
  EXPECT_STREQ(evade::policy_arithmetic_name(evade::PolicyArithmetic::kFma), "fma");
}

TEST(FmaKernels, OneRoundingPerStep) {
  // strict rounds (1 + 2^-12)^2 to 1 + 2^-11 first and gives 0; fma gives 2^-24.
  const float w = 1.0f + 0x1p-12f;
  const float wt[1] = {w}, b[1] = {-(1.0f + 0x1p-11f)}, x[1] = {w};
  float y[1];
  evade::policy_dense_input_major(1, 1, wt, b, x, y, false, evade::PolicyArithmetic::kFma);
  EXPECT_EQ(y[0], 0x1p-24f);
  evade::policy_dense_panels<1, 1, false, evade::PolicyArithmetic::kFma>(wt, b, x, y);
  EXPECT_EQ(y[0], 0x1p-24f);
  evade::policy_dense_panels<1, 1, false, evade::PolicyArithmetic::kStrict>(wt, b, x, y);
  EXPECT_EQ(y[0], 0.0f);
}

TEST(FmaKernels, StillLeftToRight) {
  // b + w0 x0 + w1 x1 with b = 1 and products 2^-24: each step a tie to even (1); any other order
  // of the sum would give 1 + 2^-23.
  const float wt[2] = {0x1p-24f, 0x1p-24f}, b[1] = {1.0f}, x[2] = {1.0f, 1.0f};
  float y[1];
  evade::policy_dense_input_major(2, 1, wt, b, x, y, false, evade::PolicyArithmetic::kFma);
  EXPECT_EQ(y[0], 1.0f);
  evade::policy_dense_panels<2, 1, false, evade::PolicyArithmetic::kFma>(wt, b, x, y);
  EXPECT_EQ(y[0], 1.0f);
}

std::vector<float> to_panels(const std::vector<float>& wt, int in, int out, int width) {
  std::vector<float> p(wt.size());
  for (int i = 0; i < in; ++i)
    for (int j = 0; j < out; ++j)
      p[static_cast<size_t>(evade::policy_panel_index(in, out, i, j, width))] =
          wt[static_cast<size_t>(i) * out + j];
  return p;
}

// One layer in every form of `fma`: input-major (reference), panels of Width through the
// dispatching entry point and through the software step, all bit-identical; and different from
// strict on random data (the arithmetic is not a no-op).
template <int In, int Out, int Width>
void expect_fma_forms_agree(std::mt19937& rng, long* differs_from_strict) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> wt(static_cast<size_t>(In) * Out), b(Out), x(In);
  for (float& v : wt) v = u(rng);
  for (float& v : b) v = u(rng);
  for (float& v : x) v = 3.0f * u(rng);
  const std::vector<float> panels = to_panels(wt, In, Out, Width);
  std::vector<float> ref(Out), panel(Out), soft(Out), strict(Out);
  evade::policy_dense_input_major(In, Out, wt.data(), b.data(), x.data(), ref.data(), true,
                                  evade::PolicyArithmetic::kFma);
  evade::policy_dense_panels<In, Out, true, evade::PolicyArithmetic::kFma, Width>(
      panels.data(), b.data(), x.data(), panel.data());
  evade::policy_dense_panels_with<In, Out, true, Width, evade::PolicyFmaSoftwareStep>(
      panels.data(), static_cast<const float*>(nullptr), b.data(), x.data(), soft.data());
  evade::policy_dense_panels<In, Out, true, evade::PolicyArithmetic::kStrict, Width>(
      panels.data(), b.data(), x.data(), strict.data());
  EXPECT_EQ(std::memcmp(ref.data(), panel.data(), sizeof(float) * Out), 0)
      << In << " x " << Out << " width " << Width;
  EXPECT_EQ(std::memcmp(ref.data(), soft.data(), sizeof(float) * Out), 0)
      << In << " x " << Out << " width " << Width;
  for (int j = 0; j < Out; ++j) *differs_from_strict += bits(ref[j]) != bits(strict[j]);
}

TEST(FmaKernels, EveryFormAndPanelWidthGivesIdenticalBits) {
  std::mt19937 rng(11);
  long differs = 0;
  for (int rep = 0; rep < 5; ++rep) {
    expect_fma_forms_agree<32, 512, 32>(rng, &differs);
    expect_fma_forms_agree<512, 256, 16>(rng, &differs);
    expect_fma_forms_agree<512, 256, 64>(rng, &differs);
    expect_fma_forms_agree<256, 6, 32>(rng, &differs);
    expect_fma_forms_agree<37, 70, 16>(rng, &differs);  // panels 16, 16, 16, 16, 6
    expect_fma_forms_agree<3, 31, 8>(rng, &differs);
  }
  EXPECT_GT(differs, 1000) << "fma and strict gave the same bits: is fma really fused?";
}

TEST(PolicyKernels, PanelWidthsGiveIdenticalBits) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  constexpr int kIn = 40, kOut = 70;
  std::vector<float> wt(kIn * kOut), b(kOut), x(kIn);
  for (float& v : wt) v = u(rng);
  for (float& v : b) v = u(rng);
  for (float& v : x) v = u(rng);
  std::vector<float> y32(kOut), y16(kOut), y8(kOut);
  evade::policy_dense_panels<kIn, kOut, false, evade::PolicyArithmetic::kStrict, 32>(
      to_panels(wt, kIn, kOut, 32).data(), b.data(), x.data(), y32.data());
  evade::policy_dense_panels<kIn, kOut, false, evade::PolicyArithmetic::kStrict, 16>(
      to_panels(wt, kIn, kOut, 16).data(), b.data(), x.data(), y16.data());
  evade::policy_dense_panels<kIn, kOut, false, evade::PolicyArithmetic::kStrict, 8>(
      to_panels(wt, kIn, kOut, 8).data(), b.data(), x.data(), y8.data());
  EXPECT_EQ(std::memcmp(y32.data(), y16.data(), sizeof(float) * kOut), 0);
  EXPECT_EQ(std::memcmp(y32.data(), y8.data(), sizeof(float) * kOut), 0);
  EXPECT_EQ(evade::policy_panel_index(kIn, kOut, 1, 17, 16), 16 * kIn + 16 + 1);
}

}  // namespace
