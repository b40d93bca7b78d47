// The runtime's harmonic obstacle forecast (runtime/harmonic_forecast.hpp): exact paths are
// forecast exactly, the model choice, noisy circles within the noise, the float forecast against
// the oracle's double ObstacleForecast (train/controllers/obstacle_forecast.hpp) it ports,
// non-finite samples, determinism; the fold of a line forecast on the benchmark's linear paths,
// the axial term on its helices and the shallow back-test at the start.
#include "evade/runtime/harmonic_forecast.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>
#include "evade/runtime/ur5e.hpp"

#include "controllers/obstacle_forecast.hpp"
#include "sim/obstacle_motion.hpp"

namespace evade {
namespace {

// A tilted circle of radius 0.15 m at `w` rad/s around (0.5, -0.2, 0.4), at time t.
void circle(double w, double t, double out[3]) {
  const double c = 0.15 * std::cos(w * t), s = 0.15 * std::sin(w * t);
  out[0] = 0.5 + c;
  out[1] = -0.2 + 0.8 * s;
  out[2] = 0.4 + 0.6 * s;
}

double distance3(const float a[3], const double b[3]) {
  double s = 0;
  for (int k = 0; k < 3; ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s);
}

void feed(HarmonicForecastState* st, const double x[3]) {
  const float f[3] = {static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2])};
  harmonic_forecast_add(HarmonicForecastConfig{}, st, f, 0.01f);
}

// Fast circles: the rate and the arc to a few millimetres (the amplitude ridge biases the rate a
// little: 12 rad/s is fitted as 11.98, 3.5 mm off after 250 ms). A slow one (3.5 rad/s: 1.4 rad of
// arc in the 0.4 s window) leaves the rate poorly determined, and the ridge trades it for the line
// terms: only the near forecast is exact.
TEST(HarmonicForecast, AnExactCircleIsForecastAlongItsArc) {
  for (double w : {3.5, 12.0, 25.0}) {
    HarmonicForecastState st;
    harmonic_forecast_reset(&st);
    for (int k = 0; k < 60; ++k) {
      double x[3];
      circle(w, k * 0.01, x);
      feed(&st, x);
    }
    const HarmonicFit& fit = st.chosen;
    EXPECT_EQ(fit.model, 2) << w;
    if (w > 10.0) {
      EXPECT_NEAR(fit.w, w, 0.05) << w;
    }
    for (double tau : {0.05, 0.15, 0.25}) {
      if (w < 10.0 && tau > 0.05) continue;
      float got[3];
      harmonic_forecast_at(st, static_cast<float>(tau), got);
      double want[3];
      circle(w, 0.59 + tau, want);
      EXPECT_LT(distance3(got, want), 5e-3) << "w " << w << " tau " << tau;
    }
  }
}

// grid_every 5: four arrivals in five start the rate's golden section from the previous
// arrival's rate instead of the grid. On a circle that speeds up from 12 to 20 rad/s (a jump of 8
// grid steps, beyond one warm search's reach) the next grid arrival finds the new rate, and the
// forecast is as good as with the grid at every arrival once the window holds the new circle only.
TEST(HarmonicForecast, WarmStartedArrivalsFollowTheRateAndTheGridCatchesAJump) {
  HarmonicForecastConfig warm_cfg;
  warm_cfg.grid_every = 5;
  HarmonicForecastState warm, grid;
  harmonic_forecast_reset(&warm);
  harmonic_forecast_reset(&grid);
  int grids = 0;
  for (int k = 0; k < 150; ++k) {
    const double t = k * 0.01, w = k < 60 ? 12.0 : 20.0, t0 = k < 60 ? 0.0 : 0.6;
    double x[3];
    circle(w, t - t0, x);
    const float f[3] = {static_cast<float>(x[0]), static_cast<float>(x[1]),
                        static_cast<float>(x[2])};
    const int before = warm.warm_arrivals;
    const bool had_harmonic = warm.harmonic[0].model == 2;
    harmonic_forecast_add(warm_cfg, &warm, f, 0.01f);
    harmonic_forecast_add(HarmonicForecastConfig{}, &grid, f, 0.01f);
    if (k > 20 && warm.warm_arrivals == 4) ++grids;  // the counter restarts at a grid arrival
    if (k > 20 && before > 0) {  // a warm arrival, or the grid if no plausible harmonic was held
      EXPECT_EQ(warm.warm_arrivals, had_harmonic ? before - 1 : 4) << k;
    }
    if (k == 59 || k == 149) {  // a window of one circle
      EXPECT_EQ(warm.chosen.model, 2) << k;
      EXPECT_NEAR(warm.chosen.w, w, 0.05) << k;  // as the grid's (the ridge's bias)
      EXPECT_NEAR(grid.chosen.w, w, 0.05) << k;
      for (double tau : {0.05, 0.15}) {
        float got[3];
        harmonic_forecast_at(warm, static_cast<float>(tau), got);
        double want[3];
        circle(w, t - t0 + tau, want);
        EXPECT_LT(distance3(got, want), 5e-3) << "k " << k << " tau " << tau;
      }
    }
  }
  EXPECT_GE(grids, 20);  // one arrival in five from k = 21 on
  EXPECT_LE(grids, 30);
}

TEST(HarmonicForecast, AStraightLineIsForecastAsALine) {
  HarmonicForecastState st;
  harmonic_forecast_reset(&st);
  const double v[3] = {1.2, -0.4, 0.3};
  for (int k = 0; k < 50; ++k) {
    const double x[3] = {0.1 + v[0] * k * 0.01, -0.3 + v[1] * k * 0.01, 0.2 + v[2] * k * 0.01};
    feed(&st, x);
  }
  const HarmonicFit& fit = st.chosen;
  ASSERT_GE(fit.model, 1);
  float got[3];
  harmonic_forecast_at(st, 0.2f, got);
  const double want[3] = {0.1 + v[0] * 0.69, -0.3 + v[1] * 0.69, 0.2 + v[2] * 0.69};
  EXPECT_LT(distance3(got, want), 1e-3);
}

TEST(HarmonicForecast, FewSamplesGiveTheLineOrTheSampleHeld) {
  HarmonicForecastState st;
  harmonic_forecast_reset(&st);
  EXPECT_EQ(st.chosen.model, 0);
  const double x0[3] = {0.3, 0.2, 0.1};
  feed(&st, x0);
  const HarmonicFit& fit = st.chosen;
  EXPECT_EQ(fit.model, 1);
  float got[3];
  harmonic_forecast_at(st, 0.1f, got);
  EXPECT_LT(distance3(got, x0), 1e-7);  // one sample: held
  for (int k = 1; k < kHarmonicMinWindow + kHarmonicBacktest - 1; ++k) {
    double x[3];
    circle(10.0, k * 0.01, x);
    feed(&st, x);
    EXPECT_EQ(st.chosen.model, 1) << k;  // too few for the harmonic
  }
}

TEST(HarmonicForecast, NonFiniteSamplesAreSkipped) {
  HarmonicForecastState st;
  harmonic_forecast_reset(&st);
  const float bad[3] = {0.1f, NAN, 0.2f};
  harmonic_forecast_add(HarmonicForecastConfig{}, &st, bad, 0.01f);
  EXPECT_EQ(st.count, 0);
  const float inf[3] = {INFINITY, 0.0f, 0.0f};
  harmonic_forecast_add(HarmonicForecastConfig{}, &st, inf, 0.01f);
  EXPECT_EQ(st.count, 0);
}

// Noisy circles (5 mm per axis, the benchmark's observation noise): the float forecast is as good
// as the double one it ports (whose back-test refits without the newest samples where this one
// reads the fits made then, on a finer grid, so single forecasts can differ by centimetres where
// the residual has two minima): mean errors against the truth at 100 ms within 3 mm of each other,
// and a few cm (the method's own error; its worst, ~11 cm at 9 rad/s, is where the back-test
// picks the line).
TEST(HarmonicForecast, MatchesTheOraclesDoubleForecastOnNoisyCircles) {
  HarmonicForecastConfig cfg;  // the double one's grid and refinement
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  double sum_gap = 0.0, sum_truth = 0.0, sum_ref_truth = 0.0;
  int harmonic = 0, compared = 0;
  for (double w : {4.0, 9.0, 16.0, 24.0}) {
    HarmonicForecastState st;
    harmonic_forecast_reset(&st);
    ObstacleForecast reference(cfg.window, 0.01);
    for (int k = 0; k < 80; ++k) {
      double x[3];
      circle(w, k * 0.01, x);
      for (double& c : x) c += noise(rng);
      feed(&st, x);
      reference.add(x);
      if (k < 45) continue;
      const HarmonicFit& fit = st.chosen;
      harmonic += fit.model == 2;
      float got[3];
      harmonic_forecast_at(st, 0.1f, got);
      double ref[3], truth[3];
      reference.predict(0.1, ref);
      circle(w, k * 0.01 + 0.1, truth);
      if (fit.model == 2 && reference.harmonic()) {
        sum_gap += distance3(got, ref);
        ++compared;
      }
      sum_truth += distance3(got, truth);
      const float ref_f[3] = {static_cast<float>(ref[0]), static_cast<float>(ref[1]),
                              static_cast<float>(ref[2])};
      sum_ref_truth += distance3(ref_f, truth);
    }
  }
  EXPECT_GT(harmonic, 100);
  EXPECT_GT(compared, 100);
  EXPECT_LT(sum_gap / compared, 5e-3);
  EXPECT_LT(sum_truth / (4 * 35), sum_ref_truth / (4 * 35) + 3e-3);
  EXPECT_LT(sum_truth / (4 * 35), 0.03);
}

// Camera-like sampling: a measurement every third cycle, 40 ms old when it arrives. The models
// are fitted at arrivals only and forecast from now between them (the fit ages by the cycle
// period): the same circle at 30 Hz within a few millimetres on every cycle, and the fit is
// unchanged (bit for bit, but its age) by a cycle without a measurement.
TEST(HarmonicForecast, BetweenArrivalsTheFitIsKeptAndForecastFromNow) {
  const double w = 12.0, latency = 0.04;
  HarmonicForecastState st;
  harmonic_forecast_reset(&st);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    const bool arrives = k % 3 == 0;
    double x[3];
    circle(w, k * 0.01 - latency, x);  // captured `latency` before now
    const float f[3] = {static_cast<float>(x[0]), static_cast<float>(x[1]),
                        static_cast<float>(x[2])};
    const HarmonicFit before = st.chosen;
    harmonic_forecast_add(HarmonicForecastConfig{}, &st, f, 0.01f, static_cast<float>(latency),
                          arrives);
    if (!arrives) {
      HarmonicFit aged = before;
      aged.age = st.chosen.age;
      EXPECT_EQ(std::memcmp(&aged, &st.chosen, sizeof(HarmonicFit)), 0) << k;
      EXPECT_FLOAT_EQ(st.chosen.age, before.age + 0.01f) << k;
    }
    if (k < 150) continue;
    ASSERT_EQ(st.chosen.model, 2) << k;
    for (double tau : {0.0, 0.1}) {
      float got[3];
      harmonic_forecast_at(st, static_cast<float>(tau), got);
      double want[3];
      circle(w, k * 0.01 + tau, want);
      worst = std::fmax(worst, distance3(got, want));
    }
  }
  EXPECT_LT(worst, 5e-3);
}

TEST(HarmonicForecast, SameSamplesGiveTheSameBits) {
  HarmonicFit fits[2];
  for (HarmonicFit& f : fits) {
    HarmonicForecastState st;
    harmonic_forecast_reset(&st);
    std::mt19937 rng(9);
    std::normal_distribution<double> noise(0.0, 0.005);
    for (int k = 0; k < 50; ++k) {
      double x[3];
      circle(14.0, k * 0.01, x);
      for (double& c : x) c += noise(rng);
      feed(&st, x);
    }
    f = st.chosen;
  }
  EXPECT_EQ(std::memcmp(&fits[0], &fits[1], sizeof(HarmonicFit)), 0);
}

// A benchmark motion (sim/obstacle_motion.hpp) in a tilted frame at `target`.
ObstacleMotion motion_at(MotionType type, const double target[3]) {
  ObstacleMotion m;
  m.type = type;
  const double e1[3] = {0.6, 0.64, 0.48}, e2[3] = {-0.8, 0.48, 0.36}, e3[3] = {0.0, -0.6, 0.8};
  for (int a = 0; a < 3; ++a) {
    m.frame.origin[a] = target[a];
    m.frame.e1[a] = e1[a];
    m.frame.e2[a] = e2[a];
    m.frame.e3[a] = e3[a];
  }
  return m;
}

// The linear paths along e1 through `target`.
ObstacleMotion linear_motion(MotionType type, double length, double speed, double accel,
                             const double target[3]) {
  ObstacleMotion m = motion_at(type, target);
  m.length = length;
  m.speed = speed;
  m.accel = accel;
  m.phase = 0.4;
  return m;
}

// The motion's nominal centre at time t plus noise on each axis, in float.
void noisy_sample(const ObstacleMotion& m, double t, std::normal_distribution<double>* noise,
                  std::mt19937* rng, float f[3]) {
  double x[3];
  m.nominal_position(t, x);
  for (int a = 0; a < 3; ++a) f[a] = static_cast<float>(x[a] + (*noise)(*rng));
}

// Feeds `motion` (plus 2 mm noise, seeded) at 100 Hz for `steps` arrivals into a forecast with
// the fold at 0.125 m and hint `hint` (null: none); per arrival from the 40th on, the error of the
// forecast 0.1 s ahead (mean) and the share of arrivals with the fold active.
struct FoldRun {
  double mean = 0, active = 0;
};
FoldRun run_fold(const ObstacleMotion& motion, const float* hint, int steps = 300) {
  HarmonicForecastConfig cfg;
  cfg.fold_min = 0.125f;
  HarmonicForecastState st;
  harmonic_forecast_reset(&st);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.002);
  FoldRun r;
  int n = 0;
  for (int k = 0; k < steps; ++k) {
    float f[3];
    noisy_sample(motion, k * 0.01, &noise, &rng, f);
    harmonic_forecast_add(cfg, &st, f, 0.01f, 0.0f, true, hint);
    if (k < 40) continue;  // the window full
    float got[3];
    harmonic_forecast_at(st, 0.1f, got);
    double want[3];
    motion.nominal_position(k * 0.01 + 0.1, want);
    r.mean += distance3(got, want);
    r.active += st.fold.active ? 1.0 : 0.0;
    ++n;
  }
  r.mean /= n;
  r.active /= n;
  return r;
}

// A constant-speed sweep to and fro along a segment centred on the target: a line forecast runs
// on past the segment's ends, the fold brings it back (at 1-1.5 m/s the mean error 0.1 s ahead
// is 0.1-0.5 of the line's; the worst is where the back-test picks the harmonic after a reversal).
TEST(HarmonicForecast, TheFoldForeseesTheReversalsOfAConstantSpeedSweep) {
  const double target[3] = {0.5, -0.2, 0.4};
  const float hint[3] = {0.5f, -0.2f, 0.4f};
  for (double length : {0.25, 0.4}) {
    for (double speed : {0.5, 1.0, 1.5}) {
      const ObstacleMotion m =
          linear_motion(MotionType::kLinearConstant, length, speed, 0.0, target);
      const FoldRun plain = run_fold(m, nullptr), folded = run_fold(m, hint);
      SCOPED_TRACE(::testing::Message() << "length " << length << " speed " << speed);
      EXPECT_EQ(plain.active, 0.0);
      EXPECT_GT(folded.active, 0.4);
      if (speed >= 1.0) {
        EXPECT_LT(folded.mean, 0.6 * plain.mean);
      } else {  // at 0.5 m/s the window has not seen the far end: the fold at 0.125 m is early
        EXPECT_LT(folded.mean, 1.3 * plain.mean);
      }
    }
  }
}

// The linear-triangular sweep accelerates and decelerates: the fold's speed test keeps it off
// most of the time (it would time the returns wrongly); and a line that passes 10 cm from the
// hint is never folded, the forecast bit for bit the one without a hint.
TEST(HarmonicForecast, TheFoldStaysOffForAcceleratingSweepsAndLinesAwayFromTheHint) {
  const double target[3] = {0.5, -0.2, 0.4};
  const float hint[3] = {0.5f, -0.2f, 0.4f};
  for (double accel : {5.0, 10.0, 15.0}) {
    const ObstacleMotion m = linear_motion(MotionType::kLinearTriangular, 0.3, 0.0, accel, target);
    EXPECT_LT(run_fold(m, hint).active, 0.3) << accel;
  }
  const ObstacleMotion m = linear_motion(MotionType::kLinearConstant, 0.3, 1.0, 0.0, target);
  const float away[3] = {0.5f - 0.08f, -0.2f + 0.06f, 0.4f};  // 0.1 m from the segment's line
  HarmonicForecastConfig cfg;
  cfg.fold_min = 0.125f;
  HarmonicForecastState with, without;
  harmonic_forecast_reset(&with);
  harmonic_forecast_reset(&without);
  for (int k = 0; k < 200; ++k) {
    double x[3];
    m.nominal_position(k * 0.01, x);
    const float f[3] = {static_cast<float>(x[0]), static_cast<float>(x[1]),
                        static_cast<float>(x[2])};
    harmonic_forecast_add(cfg, &with, f, 0.01f, 0.0f, true, away);
    harmonic_forecast_add(cfg, &without, f, 0.01f, 0.0f, true, nullptr);
    ASSERT_EQ(with.fold.active, 0) << k;
    float a[3], b[3];
    harmonic_forecast_at(with, 0.1f, a);
    harmonic_forecast_at(without, 0.1f, b);
    ASSERT_EQ(std::memcmp(a, b, sizeof a), 0) << k;
  }
}

// The centre prior on a fast circle about the target (the benchmark's circular path, 2 mm noise):
// the harmonic is fitted from 5 samples instead of 8, and over the first 15 its forecast 0.1 s
// ahead is far better than without the prior.
TEST(HarmonicForecast, TheCentrePriorFitsAShortArcAboutTheTarget) {
  const double target[3] = {0.5, -0.2, 0.4};
  ObstacleMotion m = motion_at(MotionType::kCircular, target);
  m.angular_speed = 15.0;
  m.semi_axis1 = m.semi_axis2 = 0.15;
  const float hint[3] = {0.5f, -0.2f, 0.4f};
  double mean[2] = {0, 0};
  int first_fit[2] = {-1, -1};
  for (int with = 0; with < 2; ++with) {
    HarmonicForecastConfig cfg;
    cfg.centre_weight = with ? 4.0f : 0.0f;
    HarmonicForecastState st;
    harmonic_forecast_reset(&st);
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.002);
    int n = 0;
    for (int k = 0; k < 15; ++k) {
      float f[3];
      noisy_sample(m, k * 0.01, &noise, &rng, f);
      harmonic_forecast_add(cfg, &st, f, 0.01f, 0.0f, true, hint);
      const HarmonicFit& h = st.harmonic[0];
      if (h.model == 2 && first_fit[with] < 0) first_fit[with] = k + 1;
      if (k + 1 < 8) continue;
      ASSERT_EQ(h.model, 2) << with << " " << k;
      float got[3];
      harmonic_forecast_detail::eval(h, 0.1f + h.age, got);
      double want[3];
      m.nominal_position(k * 0.01 + 0.1, want);
      mean[with] += distance3(got, want);
      ++n;
    }
    mean[with] /= n;
  }
  EXPECT_EQ(first_fit[0], kHarmonicMinWindow);
  EXPECT_EQ(first_fit[1], kHarmonicPriorMinWindow);
  EXPECT_LT(mean[1], 0.5 * mean[0]) << mean[1] << " " << mean[0];
}

// Feeds `m` (noise of `sigma` per axis, seeded) at 100 Hz for `steps` arrivals into a forecast
// with `cfg` and the hint `hint`; from arrival `from` on, the mean and the 95th percentile of the
// forecast's error 0.1 s ahead and the share of arrivals the line forecasts; the first arrival
// (1-based) the harmonic forecasts.
struct ForecastRun {
  double mean = 0, p95 = 0, line = 0;
  int first_harmonic = -1;
};
ForecastRun run_forecast(const HarmonicForecastConfig& cfg, const ObstacleMotion& m,
                         const float* hint, double sigma, int from, int steps) {
  HarmonicForecastState st;
  harmonic_forecast_reset(&st);
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0.0, sigma);
  ForecastRun r;
  std::vector<double> errors;
  for (int k = 0; k < steps; ++k) {
    float f[3];
    noisy_sample(m, k * 0.01, &noise, &rng, f);
    harmonic_forecast_add(cfg, &st, f, 0.01f, 0.0f, true, hint);
    if (st.chosen.model == 2 && r.first_harmonic < 0) r.first_harmonic = k + 1;
    if (k + 1 < from) continue;
    float got[3];
    harmonic_forecast_at(st, 0.1f, got);
    double want[3];
    m.nominal_position(k * 0.01 + 0.1, want);
    errors.push_back(distance3(got, want));
    r.line += st.chosen.model == 1 ? 1.0 : 0.0;
  }
  for (double e : errors) r.mean += e;
  r.mean /= errors.size();
  r.line /= errors.size();
  std::sort(errors.begin(), errors.end());
  r.p95 = errors[errors.size() * 95 / 100];
  return r;
}

// The benchmark's circle (radius 0.15 m) at w rad/s about the target of the tests below, which
// is also their hint.
const float kHint[3] = {0.5f, -0.2f, 0.4f};
ObstacleMotion circle_about_target(double w) {
  const double target[3] = {kHint[0], kHint[1], kHint[2]};
  ObstacleMotion m = motion_at(MotionType::kCircular, target);
  m.angular_speed = w;
  m.semi_axis1 = m.semi_axis2 = 0.15;
  return m;
}

// The benchmark's helix (the circle, 0.1 m peak to peak along the screw axis at w / 4) about
// the target: the harmonic's drift follows the axial motion only over a small part of its period,
// the axial term follows it; on a circle the axial term stays near zero and changes little.
TEST(HarmonicForecast, TheAxialTermFollowsTheHelixAlongItsScrewAxis) {
  HarmonicForecastConfig plain;
  plain.centre_weight = 4.0f;
  HarmonicForecastConfig axial = plain;
  axial.axial_ratio = 0.25f;
  for (double w : {12.0, 20.0}) {
    const ObstacleMotion circ = circle_about_target(w);
    ObstacleMotion helix = circ;
    helix.type = MotionType::kHelical;
    helix.helix_height = 0.1;
    helix.axial_ratio = 0.25;
    helix.axial_phase = 1.0;
    const ForecastRun a = run_forecast(plain, helix, kHint, 0.002, 40, 300),
                      b = run_forecast(axial, helix, kHint, 0.002, 40, 300);
    EXPECT_LT(b.mean, 0.85 * a.mean) << w << ": " << b.mean << " " << a.mean;
    const ForecastRun c = run_forecast(plain, circ, kHint, 0.002, 40, 300),
                      d = run_forecast(axial, circ, kHint, 0.002, 40, 300);
    EXPECT_LT(d.mean, 1.1 * c.mean) << w << ": " << d.mean << " " << c.mean;
  }
}

// With min_backtest 1 the back-test runs from the harmonic's second arrival (fits of one arrival
// ago) until fits of kHarmonicBacktest arrivals ago are held: on a fast circle about the target
// the harmonic forecasts from arrival 6 instead of 8 (the centre prior fits it from 5 samples),
// and over arrivals 5-12 the error 0.1 s ahead is about halved.
TEST(HarmonicForecast, AShallowBacktestForecastsTheHarmonicEarly) {
  HarmonicForecastConfig deep;
  deep.centre_weight = 4.0f;
  HarmonicForecastConfig shallow = deep;
  shallow.min_backtest = 1;
  const ObstacleMotion circ = circle_about_target(20.0);
  const ForecastRun a = run_forecast(deep, circ, kHint, 0.002, 5, 12),
                    b = run_forecast(shallow, circ, kHint, 0.002, 5, 12);
  EXPECT_EQ(a.first_harmonic, kHarmonicPriorMinWindow + kHarmonicBacktest);
  EXPECT_EQ(b.first_harmonic, kHarmonicPriorMinWindow + 1);
  EXPECT_LT(b.mean, 0.8 * a.mean);
}

// A camera at `rate` Hz 40 ms late (docs/perception.md; `camera`: 30 Hz): captures every 1/rate
// s, each arriving at the first 10 ms cycle 40 ms after it, with its age. Per cycle from `from`
// on, the error of the forecast 0.1 s ahead of now (mean).
double camera_forecast_error(const HarmonicForecastConfig& cfg, const ObstacleMotion& m,
                             double rate, double sigma, int from, int steps) {
  HarmonicForecastState st;
  harmonic_forecast_reset(&st);
  std::mt19937 rng(33);
  std::normal_distribution<double> noise(0.0, sigma);
  int next = 0;  // the next capture
  double sum = 0;
  int n = 0;
  for (int k = 0; k < steps; ++k) {
    const double now = k * 0.01, capture = next / rate;
    float f[3] = {0, 0, 0};
    const bool arrived = capture + 0.04 <= now + 1e-9;
    if (arrived) {
      noisy_sample(m, capture, &noise, &rng, f);
      ++next;
    }
    harmonic_forecast_add(cfg, &st, f, 0.01f, static_cast<float>(now - capture), arrived, kHint);
    if (k < from) continue;
    float got[3];
    harmonic_forecast_at(st, 0.1f, got);
    double want[3];
    m.nominal_position(now + 0.1, want);
    sum += distance3(got, want);
    ++n;
  }
  return sum / n;
}

// The line's span: at 100 Hz 0.075 s holds the newest 8 samples, so the forecast is the one
// without it bit for bit; from a 30 Hz camera the line reads 3 samples (67 ms) instead of 8
// (0.23 s, more than a fast sweep's half), and the fold's speed test windows of 3 (from a 15 Hz
// one, 2 samples in 0.075 s, the newest 8 as without it): on a 0.3 m
// constant-speed sweep through the target, over its first half second (where the closed loop's
// collisions are) the mean error 0.1 s ahead falls by 31 % at 1 m/s and 16 % at 1.5 m/s; at
// 0.5 m/s both windows lie within a half sweep, at 2 m/s (a half sweep in 75 ms) neither does,
// and the two are equal.
TEST(HarmonicForecast, TheLineSpansATimeNotASampleCount) {
  HarmonicForecastConfig off;
  off.fold_min = 0.125f;
  off.centre_weight = 4.0f;
  off.min_backtest = 1;
  HarmonicForecastConfig span = off;
  span.line_span = 0.075f;
  const double target[3] = {kHint[0], kHint[1], kHint[2]};
  for (double speed : {0.5, 1.0, 1.5, 2.0}) {
    const ObstacleMotion m = linear_motion(MotionType::kLinearConstant, 0.3, speed, 0.0, target);
    HarmonicForecastState a, b;
    harmonic_forecast_reset(&a);
    harmonic_forecast_reset(&b);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.005);
    for (int k = 0; k < 200; ++k) {
      float f[3];
      noisy_sample(m, k * 0.01, &noise, &rng, f);
      harmonic_forecast_add(off, &a, f, 0.01f, 0.0f, true, kHint);
      harmonic_forecast_add(span, &b, f, 0.01f, 0.0f, true, kHint);
      ASSERT_EQ(std::memcmp(&a.chosen, &b.chosen, sizeof(HarmonicFit)), 0) << speed << " " << k;
      ASSERT_EQ(std::memcmp(&a.fold, &b.fold, sizeof(LineFold)), 0) << speed << " " << k;
    }
    double e_off = 0, e_span = 0;
    for (int p = 0; p < 16; ++p) {  // the sweep's phase at the first measurement
      ObstacleMotion early = m;
      early.phase = p * (2.0 * ur5e::kPi / 16.0);
      e_off += camera_forecast_error(off, early, 30.0, 0.01, 10, 50);
      e_span += camera_forecast_error(span, early, 30.0, 0.01, 10, 50);
      // At 15 Hz 2 samples lie within 0.075 s: the newest 8 as without the span.
      EXPECT_EQ(camera_forecast_error(span, early, 15.0, 0.01, 10, 50),
                camera_forecast_error(off, early, 15.0, 0.01, 10, 50));
    }
    const double bound = speed == 1.0 || speed == 1.5 ? 0.9 : 1.05;
    EXPECT_LT(e_span, bound * e_off) << speed << ": " << e_span / 16 << " " << e_off / 16;
  }
}

}  // namespace
}  // namespace evade
