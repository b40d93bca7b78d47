// Harmonic obstacle forecast (docs/safety_filter.md, "Planning"): the obstacle's future centre
// from its observed centres only, each kept at its capture time (its age grows by the cycle
// period every cycle; times are relative to now, t = 0). Two models are fitted by least squares:
//   line      x(t) = p + v t over the newest kHarmonicLineWindow samples;
//   harmonic  x(t) = c + d t + a cos(w t) + b sin(w t) over the newest `window` samples, one rate
//             w for all three axes: a grid min_rate, min_rate + rate_step, ... max_rate, then
//             `refine` golden-section fits within one grid step of the grid's best (by residual):
//             circles, ellipses and helices, and straight segments (a, b small).
// A back-test picks the model: both are fitted without the newest kHarmonicBacktest samples and
// the one that forecast those samples better is refitted on all of them (the harmonic by the
// refinement around the back-test's rate, and only if its amplitudes are plausible). The float
// counterpart of train/controllers/obstacle_forecast.hpp (the oracle's `obstacle=observed`), for
// the safety filter's planner: heap-free, exception-free, fixed loop bounds, canonical arithmetic
// (docs/arithmetic.md; cos/sin of every sample's time from det_sin_cos). The caller owns
// HarmonicForecastState.
#pragma once

#include <cmath>  // std::sqrt only (correctly rounded by IEEE: bit-exact everywhere)

#include "evade/runtime/det_math.hpp"
#include "evade/runtime/finite.hpp"
#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

constexpr int kHarmonicMaxWindow = 40;
constexpr int kHarmonicMinWindow = 8;  // fewer samples: the line only
constexpr int kHarmonicLineWindow = 8;
constexpr int kHarmonicBacktest = 3;
constexpr int kHarmonicHistory = kHarmonicMaxWindow + kHarmonicBacktest;
constexpr int kHarmonicMaxRates = 256;  // grid points
constexpr int kHarmonicMaxRefine = 32;  // golden-section steps

struct HarmonicForecastConfig {
  int window = 40;          // samples of the harmonic fit (kHarmonicMinWindow..kHarmonicMaxWindow)
  float min_rate = 1.0f;    // [rad/s] the grid of angular rates
  float max_rate = 27.0f;   // [rad/s] (above the benchmark's 8 pi)
  float rate_step = 0.25f;  // [rad/s]
  int refine = 16;          // golden-section fits (0..kHarmonicMaxRefine; below 2: none)
  // Ridge on the amplitudes [m^2 per unit]: a slow rate over a short window makes cos and sin
  // nearly collinear with 1 and t; without it the fit trades huge cancelling amplitudes for noise.
  float ridge = 1e-4f;
  float max_amplitude = 1.0f;  // [m] a harmonic fit with a larger amplitude is implausible
};

// Caller-owned; harmonic_forecast_reset() before the first sample. Samples are kept newest first
// (index 0), so a fit reads them in order without index arithmetic.
struct HarmonicForecastState {
  float centre[kHarmonicHistory][3];  // observed centres
  float offset[kHarmonicHistory][3];  // centre less the newest centre (what the fits read)
  float age[kHarmonicHistory];        // [s] each sample's capture time before now
  int count;                          // samples held (0..kHarmonicHistory)
};

// The chosen model, times relative to the newest sample. model 0: no samples (origin);
// 1: line (coef[a][0] + coef[a][1] t); 2: harmonic (+ coef[a][2] cos wt + coef[a][3] sin wt).
struct HarmonicFit {
  int model;
  float w;
  float coef[3][4];
};

inline void harmonic_forecast_reset(HarmonicForecastState* s) {
  for (int i = 0; i < kHarmonicHistory; ++i) {
    for (int a = 0; a < 3; ++a) {
      s->centre[i][a] = 0.0f;
      s->offset[i][a] = 0.0f;
    }
    s->age[i] = 0.0f;
  }
  s->count = 0;
}

// One cycle: every sample ages by dt; a new measurement (is_new), captured `age` seconds ago, is
// appended (a non-finite one, or one older than the newest held, is skipped: the caller decides
// whether a gap means reset). Uniform, fresh sampling (the `ideal` perception): age 0, new every
// cycle.
inline void harmonic_forecast_add(HarmonicForecastState* s, const float centre[3], float dt,
                                  float age = 0.0f, bool is_new = true) {
  for (int i = 0; i < kHarmonicHistory; ++i) s->age[i] = s->age[i] + dt;
  if (!is_new) return;
  if (!(is_finite(centre[0]) && is_finite(centre[1]) && is_finite(centre[2]))) return;
  if (!(age >= 0.0f && age < 1.0f)) return;
  if (s->count > 0 && !(age < s->age[0])) return;
  const int kept = s->count < kHarmonicHistory ? s->count : kHarmonicHistory - 1;
  for (int i = kept; i > 0; --i) {
    for (int a = 0; a < 3; ++a) s->centre[i][a] = s->centre[i - 1][a];
    s->age[i] = s->age[i - 1];
  }
  for (int a = 0; a < 3; ++a) s->centre[0][a] = centre[a];
  s->age[0] = age;
  s->count = kept + 1;
  // Relative to the newest sample (translation invariance: the constant term absorbs it, and
  // the normal equations stay small in float).
  for (int i = 0; i < s->count; ++i)
    for (int a = 0; a < 3; ++a) s->offset[i][a] = s->centre[i][a] - s->centre[0][a];
}

namespace harmonic_forecast_detail {

// Sample i (0: the newest) relative to the newest; its time relative to now (-its age) in *t.
inline void sample(const HarmonicForecastState& s, int i, float x[3], float* t = nullptr) {
  for (int a = 0; a < 3; ++a) x[a] = s.offset[i][a];
  if (t) *t = -s.age[i];
}

// The sums of the normal equations over samples first .. first + n - 1 on the basis
// {1, t, cos wt, sin wt}: the line's part, which no rate changes, ...
struct LineSums {
  float one, t, tt;  // sum of 1, t, t^2
  float x[3], tx[3];
  float xx;  // sum of |x|^2
};

// ... and the part of one rate w (cos wt = c, sin wt = s).
struct RateSums {
  float c, s, tc, ts, cc, cs, ss;
  float xc[3], xs[3];
};

inline LineSums line_sums(const HarmonicForecastState& s, int first, int n) {
  LineSums m{0, 0, 0, {0, 0, 0}, {0, 0, 0}, 0};
  for (int i = first; i < first + n; ++i) {
    const float t = -s.age[i];
    const float* x = s.offset[i];
    m.one = m.one + 1.0f;
    m.t = m.t + t;
    m.tt = m.tt + t * t;
    for (int a = 0; a < 3; ++a) {
      m.x[a] = m.x[a] + x[a];
      m.tx[a] = m.tx[a] + t * x[a];
    }
    m.xx = m.xx + ((x[0] * x[0] + x[1] * x[1]) + x[2] * x[2]);
  }
  return m;
}

// The rate's sums from each sample's cos and sin (c[k], sn[k] for sample first + k).
inline RateSums rate_sums(const HarmonicForecastState& s, int first, int n, const float* c,
                          const float* sn) {
  RateSums m{0, 0, 0, 0, 0, 0, 0, {0, 0, 0}, {0, 0, 0}};
  for (int k = 0; k < n; ++k) {
    const float t = -s.age[first + k];
    const float* x = s.offset[first + k];
    m.c = m.c + c[k];
    m.s = m.s + sn[k];
    m.tc = m.tc + t * c[k];
    m.ts = m.ts + t * sn[k];
    m.cc = m.cc + c[k] * c[k];
    m.cs = m.cs + c[k] * sn[k];
    m.ss = m.ss + sn[k] * sn[k];
    for (int a = 0; a < 3; ++a) {
      m.xc[a] = m.xc[a] + c[k] * x[a];
      m.xs[a] = m.xs[a] + sn[k] * x[a];
    }
  }
  return m;
}

// Solves the normal equations on the first `terms` of the basis (2: the line, from `line`
// alone; 4: the harmonic, amplitudes with the ridge): the coefficients (relative to the newest
// sample) and the residual |X|^2 - x . b; false if singular.
inline bool solve(const LineSums& line, const RateSums* rate, float ridge, int terms,
                  float coef[3][4], float* residual) {
  float A[4][4] = {{line.one, line.t, 0, 0}, {line.t, line.tt, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}};
  float b[3][4];
  for (int a = 0; a < 3; ++a) {
    b[a][0] = line.x[a];
    b[a][1] = line.tx[a];
    b[a][2] = rate ? rate->xc[a] : 0.0f;
    b[a][3] = rate ? rate->xs[a] : 0.0f;
  }
  if (terms > 2 && rate) {
    A[0][2] = A[2][0] = rate->c;
    A[0][3] = A[3][0] = rate->s;
    A[1][2] = A[2][1] = rate->tc;
    A[1][3] = A[3][1] = rate->ts;
    A[2][2] = rate->cc + ridge;
    A[2][3] = A[3][2] = rate->cs;
    A[3][3] = rate->ss + ridge;
  } else {
    terms = 2;
  }
  // Cholesky of the terms x terms block, then three solves.
  float L[4][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}};
  for (int i = 0; i < terms; ++i) {
    for (int j = 0; j <= i; ++j) {
      float acc = A[i][j];
      for (int k = 0; k < j; ++k) acc = acc - L[i][k] * L[j][k];
      if (i == j) {
        if (!(acc > 0.0f)) return false;
        L[i][i] = std::sqrt(acc);
      } else {
        L[i][j] = acc / L[j][j];
      }
    }
  }
  float res = line.xx;
  for (int a = 0; a < 3; ++a) {
    float y[4] = {0, 0, 0, 0};
    for (int i = 0; i < terms; ++i) {
      float acc = b[a][i];
      for (int k = 0; k < i; ++k) acc = acc - L[i][k] * y[k];
      y[i] = acc / L[i][i];
    }
    for (int i = 0; i < 4; ++i) coef[a][i] = 0.0f;
    for (int i = terms - 1; i >= 0; --i) {
      float acc = y[i];
      for (int k = i + 1; k < terms; ++k) acc = acc - L[k][i] * coef[a][k];
      coef[a][i] = acc / L[i][i];
    }
    for (int r = 0; r < terms; ++r) res = res - coef[a][r] * b[a][r];
  }
  *residual = res;
  return is_finite(res);
}

// The harmonic at rate w over samples first .. first + n - 1 (n <= kHarmonicMaxWindow).
inline bool fit_rate_at(const HarmonicForecastState& s, const HarmonicForecastConfig& cfg,
                        const LineSums& line, int first, int n, float w, float coef[3][4],
                        float* residual) {
  float c[kHarmonicMaxWindow], sn[kHarmonicMaxWindow];
  for (int k = 0; k < n; ++k) det_sin_cos(w * -s.age[first + k], &sn[k], &c[k]);
  const RateSums rate = rate_sums(s, first, n, c, sn);
  return solve(line, &rate, cfg.ridge, 4, coef, residual);
}

// The line over the newest kHarmonicLineWindow samples from `first` on (fewer if fewer are
// held): model 1, or model 1 holding the sample if only one.
inline void fit_line(const HarmonicForecastState& s, int first, HarmonicFit* f) {
  int n = s.count - first;
  if (n > kHarmonicLineWindow) n = kHarmonicLineWindow;
  f->model = 1;
  f->w = 0.0f;
  for (int a = 0; a < 3; ++a)
    for (int r = 0; r < 4; ++r) f->coef[a][r] = 0.0f;
  float x[3];
  sample(s, first, x);
  for (int a = 0; a < 3; ++a) f->coef[a][0] = x[a];  // hold
  float res;
  float coef[3][4];
  if (n >= 2 && solve(line_sums(s, first, n), nullptr, 0.0f, 2, coef, &res))
    for (int a = 0; a < 3; ++a)
      for (int r = 0; r < 4; ++r) f->coef[a][r] = coef[a][r];
}

inline bool plausible(const HarmonicFit& f, const HarmonicForecastConfig& cfg) {
  const float m2 = cfg.max_amplitude * cfg.max_amplitude;
  for (int a = 0; a < 3; ++a)
    if (!(f.coef[a][2] * f.coef[a][2] + f.coef[a][3] * f.coef[a][3] <= m2)) return false;
  return true;
}

// The harmonic over up to cfg.window samples from `first` on; false if too few or singular.
// seed_rate > 0: only the refinement, around it (the rate the back-test found); otherwise the
// grid first.
inline bool fit_harmonic(const HarmonicForecastState& s, const HarmonicForecastConfig& cfg,
                         int first, float seed_rate, HarmonicFit* best) {
  const int window = cfg.window < kHarmonicMinWindow
                         ? kHarmonicMinWindow
                         : (cfg.window > kHarmonicMaxWindow ? kHarmonicMaxWindow : cfg.window);
  int n = s.count - first;
  if (n > window) n = window;
  if (n < kHarmonicMinWindow) return false;
  const LineSums line = line_sums(s, first, n);
  bool have = false;
  float best_res = 0.0f;
  // Fits at rate w, keeps the best; returns the residual (3e38 if singular).
  auto fit_rate = [&](float w) {
    float coef[3][4];
    float res;
    if (!fit_rate_at(s, cfg, line, first, n, w, coef, &res)) return 3.0e38f;
    if (!have || res < best_res) {
      have = true;
      best_res = res;
      best->w = w;
      for (int a = 0; a < 3; ++a)
        for (int r = 0; r < 4; ++r) best->coef[a][r] = coef[a][r];
    }
    return res;
  };
  const float step = cfg.rate_step > 1e-3f ? cfg.rate_step : 1e-3f;
  float centre = seed_rate;
  if (!(seed_rate > 0.0f)) {
    // The grid only brackets the rate (the fits that are kept are the direct ones below), so
    // each sample's cos and sin step from one rate to the next by the angle-addition rotation
    // (two det_sin_cos per sample instead of one per sample and rate; ~1e-6 off after 100 steps).
    float c[kHarmonicMaxWindow], sn[kHarmonicMaxWindow], cd[kHarmonicMaxWindow],
        sd[kHarmonicMaxWindow];
    for (int k = 0; k < n; ++k) {
      const float t = -s.age[first + k];
      det_sin_cos(cfg.min_rate * t, &sn[k], &c[k]);
      det_sin_cos(step * t, &sd[k], &cd[k]);
    }
    bool found = false;
    float grid_res = 0.0f;
    for (int i = 0; i < kHarmonicMaxRates; ++i) {
      const float w = cfg.min_rate + static_cast<float>(i) * step;
      if (w > cfg.max_rate) break;
      const RateSums rate = rate_sums(s, first, n, c, sn);
      float coef[3][4], res;
      if (solve(line, &rate, cfg.ridge, 4, coef, &res) && (!found || res < grid_res)) {
        found = true;
        grid_res = res;
        centre = w;
      }
      for (int k = 0; k < n; ++k) {
        const float c_next = c[k] * cd[k] - sn[k] * sd[k];
        sn[k] = sn[k] * cd[k] + c[k] * sd[k];
        c[k] = c_next;
      }
    }
    if (!found) return false;
  }
  fit_rate(centre);
  // Golden section within one grid step of the centre (one fit per step): the rate is
  // continuous, and a grid alone leaves a phase error that grows along the forecast.
  const int refine =
      cfg.refine < 0 ? 0 : (cfg.refine > kHarmonicMaxRefine ? kHarmonicMaxRefine : cfg.refine);
  if (refine >= 2) {
    const float g = 0.618034f;
    float lo = centre - step, hi = centre + step;
    float w1 = hi - g * (hi - lo), w2 = lo + g * (hi - lo);
    float r1 = fit_rate(w1), r2 = fit_rate(w2);
    for (int it = 2; it < refine; ++it) {
      if (r1 < r2) {
        hi = w2;
        w2 = w1;
        r2 = r1;
        w1 = hi - g * (hi - lo);
        r1 = fit_rate(w1);
      } else {
        lo = w1;
        w1 = w2;
        r1 = r2;
        w2 = lo + g * (hi - lo);
        r2 = fit_rate(w2);
      }
    }
  }
  if (!have) return false;
  best->model = 2;
  return true;
}

// Model value at time t (relative to the newest sample), relative to the newest sample.
inline void eval_relative(const HarmonicFit& f, float t, float out[3]) {
  float sn = 0.0f, c = 1.0f;
  if (f.model == 2) det_sin_cos(f.w * t, &sn, &c);
  for (int a = 0; a < 3; ++a) {
    float x = f.coef[a][0] + f.coef[a][1] * t;
    if (f.model == 2) x = (x + f.coef[a][2] * c) + f.coef[a][3] * sn;
    out[a] = x;
  }
}

}  // namespace harmonic_forecast_detail

// Fits the model to the samples held (see the top of the file). Coefficients are absolute.
inline HarmonicFit harmonic_forecast_fit(const HarmonicForecastConfig& cfg,
                                         const HarmonicForecastState& s) {
  using namespace harmonic_forecast_detail;
  HarmonicFit out;
  out.model = 0;
  out.w = 0.0f;
  for (int a = 0; a < 3; ++a)
    for (int r = 0; r < 4; ++r) out.coef[a][r] = 0.0f;
  if (s.count <= 0) return out;
  fit_line(s, 0, &out);
  if (s.count >= kHarmonicMinWindow + kHarmonicBacktest) {
    // Back-test: fitted without the newest kHarmonicBacktest samples, which forecast them better?
    HarmonicFit line_bt, harm_bt;
    fit_line(s, kHarmonicBacktest, &line_bt);
    if (fit_harmonic(s, cfg, kHarmonicBacktest, 0.0f, &harm_bt) && plausible(harm_bt, cfg)) {
      float err_line = 0.0f, err_harm = 0.0f;
      for (int age = kHarmonicBacktest - 1; age >= 0; --age) {
        float x[3], pl[3], ph[3], t;
        sample(s, age, x, &t);
        eval_relative(line_bt, t, pl);
        eval_relative(harm_bt, t, ph);
        for (int a = 0; a < 3; ++a) {
          err_line = err_line + (pl[a] - x[a]) * (pl[a] - x[a]);
          err_harm = err_harm + (ph[a] - x[a]) * (ph[a] - x[a]);
        }
      }
      HarmonicFit harm;
      // Refitted on all samples around the back-test's rate (the grid again would cost as much
      // as everything else).
      if (err_harm < err_line && fit_harmonic(s, cfg, 0, harm_bt.w, &harm) && plausible(harm, cfg))
        out = harm;
    }
  }
  for (int a = 0; a < 3; ++a) out.coef[a][0] = out.coef[a][0] + s.centre[0][a];
  return out;
}

// The forecast centre `tau` seconds after the newest sample (model 0: the origin).
inline void harmonic_forecast_at(const HarmonicFit& f, float tau, float out[3]) {
  harmonic_forecast_detail::eval_relative(f, tau, out);
}

}  // namespace evade
EVADE_STRICT_FP_END
