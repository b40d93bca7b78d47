// Harmonic obstacle forecast (docs/safety_filter.md, "Planning"): the obstacle's future centre
// from its observed centres only, each kept at its capture time (its age grows by the cycle
// period every cycle; times are relative to now, t = 0). Two models are fitted by least squares:
//   line      x(t) = p + v t over the newest kHarmonicLineWindow samples (with line_span > 0:
//             those captured within line_span of the newest, if kHarmonicLineMinSamples or more);
//   harmonic  x(t) = c + d t + a cos(w t) + b sin(w t) over the newest `window` samples, one rate
//             w for all three axes: a grid min_rate, min_rate + rate_step, ... max_rate, then
//             `refine` golden-section fits within one grid step of the grid's best (by residual):
//             circles, ellipses and helices, and straight segments (a, b small). With
//             grid_every > 1 the grid runs at one arrival in grid_every; between, the golden
//             section searches one grid step around the previous arrival's rate (warm start).
// Both are fitted when a measurement arrives. A back-test picks the model: of the two fits made
// kHarmonicBacktest arrivals before (without the newest samples), the one that forecast the
// newest samples better names the model of this arrival's fits (the harmonic only if its
// amplitudes are plausible); until then, the line. Between arrivals the fit is kept.
// Two options use a hint, the target (the benchmark's paths are centred on it).
// The fold (fold_min > 0, a hint given): a chosen line that passes within fold_offset
// of the hint, while the obstacle moves at constant speed, is folded back into [-half, half] from
// the line's foot of the hint, half the larger of fold_min and the farthest held sample from the
// foot: an obstacle sweeping to and fro along a segment centred on the target (the benchmark's
// linear-constant paths) comes back from the segment's ends, which a line does not foresee.
// The centre prior (centre_weight > 0, a hint given): the harmonic's c (its centre now) is drawn
// to the hint with the weight of centre_weight samples, and the harmonic is fitted from
// kHarmonicPriorMinWindow samples instead of kHarmonicMinWindow: the benchmark's circles,
// ellipses and helices are centred on the target (the helix's centre 5 cm off it at most), so
// a few samples of arc fix the rest. Without it a short arc leaves c, d, a and b nearly collinear.
// The axial term (axial_ratio r > 0): the harmonic's motion along the normal of its plane,
// n = unit(a x b), is fitted again as alpha + beta t + e cos(r w t) + f sin(r w t) (the centre
// prior on alpha, a ridge on e and f) and replaces the harmonic's own component along n: the
// benchmark's helix oscillates along its screw axis at w / 4, which the drift d t follows only
// over a small part of the axial period. Circles fit e = f ~ 0.
// The float counterpart of train/controllers/obstacle_forecast.hpp (the oracle's
// `obstacle=observed`; without the hint's options), for the safety filter's planner: heap-free,
// exception-free, fixed loop bounds, canonical arithmetic (docs/arithmetic.md; cos/sin from
// det_sin_cos, stepped along the grid by rotation). The caller owns HarmonicForecastState.
#pragma once

// std::sqrt only: IEEE-754 requires it correctly rounded, so it is bit-exact everywhere, and with
// -fno-math-errno it compiles to vsqrt on the M7 (firmware_m7_image fails on any libm symbol).
#include <cmath>

#include "evade/runtime/det_math.hpp"
#include "evade/runtime/finite.hpp"
#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

constexpr int kHarmonicMaxWindow = 40;
constexpr int kHarmonicMinWindow = 8;       // fewer samples: the line only ...
constexpr int kHarmonicPriorMinWindow = 5;  // ... or, with the centre prior, fewer than these
constexpr int kHarmonicLineWindow = 8;
constexpr int kHarmonicLineMinSamples = 3;  // within line_span, or line_span does not apply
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
  // The grid at one arrival in grid_every (1: every arrival), and whenever the previous arrival
  // has no plausible harmonic; between, a warm start from the previous arrival's rate.
  int grid_every = 1;
  // Ridge on the amplitudes [m^2 per unit]: a slow rate over a short window makes cos and sin
  // nearly collinear with 1 and t; without it the fit trades huge cancelling amplitudes for noise.
  float ridge = 1e-4f;
  float max_amplitude = 1.0f;  // [m] a harmonic fit with a larger amplitude is implausible
  // The fold (fold_min 0: off; see the top of the file).
  float fold_min = 0.0f;              // [m] the least half-length
  float fold_offset = 0.05f;          // [m] the line passes this close to the hint or closer
  float fold_speed_tolerance = 0.2f;  // constant speed: within this share of the line's ...
  float fold_speed_slack = 0.15f;     // [m/s] ... plus this
  int fold_memory = 2;                // arrivals the fold outlasts a failed speed test
  // The centre prior (0: off; a hint given): the harmonic's centre now, c, is drawn to the hint
  // with the weight of centre_weight samples, and the harmonic is fitted from
  // kHarmonicPriorMinWindow samples on.
  float centre_weight = 0.0f;  // [samples]
  // The axial term (0: off; see the top of the file): the axial rate's share of the rate w.
  float axial_ratio = 0.0f;
  float axial_ridge = 1e-2f;  // on e and f, as `ridge` on a and b
  // The back-test's fits are kHarmonicBacktest arrivals old, or as few as this when those are not
  // held (1..kHarmonicBacktest): the harmonic may then forecast from its second arrival on.
  int min_backtest = kHarmonicBacktest;
  // The line's span (0: off, the newest kHarmonicLineWindow samples): the line over the samples
  // captured within line_span of the newest if they are kHarmonicLineMinSamples or more (else
  // the newest kHarmonicLineWindow; never more), and the fold's speed test over windows of as
  // many. At 100 Hz 0.075 s holds the same 8; a 30 Hz camera's 8 span 0.23 s, more than a fast
  // sweep's half, its 3 within 0.075 s 67 ms; a 15 Hz one has 2 there, so it keeps the 8.
  float line_span = 0.0f;  // [s]
};

// The fold of a line forecast (fold_min > 0): along dir from origin into [-half, half].
struct LineFold {
  int active;
  float origin[3];
  float dir[3];  // unit
  float half;    // [m]
};

// A fitted model. model 0: none (the origin); 1: line (coef[a][0] + coef[a][1] t);
// 2: harmonic (+ coef[a][2] cos wt + coef[a][3] sin wt), its component along `normal` replaced
// by axial[0] + axial[1] t + axial[2] cos(w_axial t) + axial[3] sin(w_axial t) if w_axial > 0.
// t = 0 is the cycle it was fitted in, `age` seconds ago; coefficients relative to the newest
// sample of that cycle inside the fit functions, absolute once stored in the state.
struct HarmonicFit {
  int model;
  float w;
  float coef[3][4];
  float age;      // [s]
  float w_axial;  // [rad/s] (0: no axial term)
  float normal[3];
  float axial[4];
};

// Caller-owned; harmonic_forecast_reset() before the first sample. Samples are kept newest first
// (index 0), so a fit reads them in order without index arithmetic. The models are fitted when
// a measurement arrives and kept for kHarmonicBacktest more arrivals: the back-test of an arrival
// reads the fits made kHarmonicBacktest arrivals before, on the samples before the newest ones.
struct HarmonicForecastState {
  float centre[kHarmonicHistory][3];        // observed centres
  float offset[kHarmonicHistory][3];        // centre less the newest centre (what the fits read)
  float age[kHarmonicHistory];              // [s] each sample's capture time before now
  int count;                                // samples held (0..kHarmonicHistory)
  HarmonicFit line[kHarmonicBacktest + 1];  // at the newest arrivals, newest first
  HarmonicFit harmonic[kHarmonicBacktest + 1];  // model 0 where none was plausible
  HarmonicFit chosen;                           // the forecast: line[0] or harmonic[0]
  LineFold fold;                                // the chosen line's (active 0: none)
  int fold_memory;                              // arrivals the constant speed is still believed
  int warm_arrivals;  // arrivals left before the next grid search (grid_every > 1)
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
  const HarmonicFit none{};
  for (int i = 0; i <= kHarmonicBacktest; ++i) {
    s->line[i] = none;
    s->harmonic[i] = none;
  }
  s->chosen = none;
  const LineFold no_fold{0, {0, 0, 0}, {0, 0, 0}, 0.0f};
  s->fold = no_fold;
  s->fold_memory = 0;
  s->warm_arrivals = 0;
}

namespace harmonic_forecast_detail {

// The sums of the normal equations over the newest n samples on the basis {1, t, cos wt, sin wt}:
// the line's part, which no rate changes, ...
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

inline LineSums line_sums(const HarmonicForecastState& s, int n) {
  LineSums m{0, 0, 0, {0, 0, 0}, {0, 0, 0}, 0};
  for (int i = 0; i < n; ++i) {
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

// The rate's sums from each sample's cos and sin (c[k], sn[k] for sample k).
inline RateSums rate_sums(const HarmonicForecastState& s, int n, const float* c, const float* sn) {
  RateSums m{0, 0, 0, 0, 0, 0, 0, {0, 0, 0}, {0, 0, 0}};
  for (int k = 0; k < n; ++k) {
    const float t = -s.age[k];
    const float* x = s.offset[k];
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

// The Cholesky factor L (A = L L^T) of the terms x terms block of A (terms <= 4; the rest of L
// 0); false if the block is not positive definite.
inline bool cholesky(const float A[4][4], int terms, float L[4][4]) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) L[i][j] = 0.0f;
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
  return true;
}

// x with L L^T x = b on the first `terms` entries (the rest 0): forward, then back substitution.
inline void cholesky_solve(const float L[4][4], int terms, const float b[4], float x[4]) {
  float y[4] = {0, 0, 0, 0};
  for (int i = 0; i < terms; ++i) {
    float acc = b[i];
    for (int k = 0; k < i; ++k) acc = acc - L[i][k] * y[k];
    y[i] = acc / L[i][i];
  }
  for (int i = 0; i < 4; ++i) x[i] = 0.0f;
  for (int i = terms - 1; i >= 0; --i) {
    float acc = y[i];
    for (int k = i + 1; k < terms; ++k) acc = acc - L[k][i] * x[k];
    x[i] = acc / L[i][i];
  }
}

// Solves the normal equations of the line (rate null: {1, t}) or the harmonic (all four terms,
// amplitudes with the ridge): the coefficients (relative to the newest sample) and the residual
// |X|^2 - x . b; false if singular.
inline bool solve(const LineSums& line, const RateSums* rate, float ridge, float coef[3][4],
                  float* residual) {
  const int terms = rate ? 4 : 2;
  float A[4][4] = {{line.one, line.t, 0, 0}, {line.t, line.tt, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}};
  float b[3][4];
  for (int a = 0; a < 3; ++a) {
    b[a][0] = line.x[a];
    b[a][1] = line.tx[a];
    b[a][2] = rate ? rate->xc[a] : 0.0f;
    b[a][3] = rate ? rate->xs[a] : 0.0f;
  }
  if (rate) {
    A[0][2] = A[2][0] = rate->c;
    A[0][3] = A[3][0] = rate->s;
    A[1][2] = A[2][1] = rate->tc;
    A[1][3] = A[3][1] = rate->ts;
    A[2][2] = rate->cc + ridge;
    A[2][3] = A[3][2] = rate->cs;
    A[3][3] = rate->ss + ridge;
  }
  // Cholesky of the terms x terms block, then three solves.
  float L[4][4];
  if (!cholesky(A, terms, L)) return false;
  float res = line.xx;
  for (int a = 0; a < 3; ++a) {
    cholesky_solve(L, terms, b[a], coef[a]);
    for (int r = 0; r < terms; ++r) res = res - coef[a][r] * b[a][r];
  }
  *residual = res;
  return is_finite(res);
}

// The harmonic at rate w over the newest n samples (n <= kHarmonicMaxWindow).
inline bool fit_rate_at(const HarmonicForecastState& s, const HarmonicForecastConfig& cfg,
                        const LineSums& line, int n, float w, float coef[3][4], float* residual) {
  float c[kHarmonicMaxWindow], sn[kHarmonicMaxWindow];
  for (int k = 0; k < n; ++k) det_sin_cos(w * -s.age[k], &sn[k], &c[k]);
  const RateSums rate = rate_sums(s, n, c, sn);
  return solve(line, &rate, cfg.ridge, coef, residual);
}

// How many of the newest samples the line reads: kHarmonicLineWindow (fewer if fewer are held),
// or with line_span those captured within it of the newest if they are kHarmonicLineMinSamples
// or more (a rate of 30 Hz or more; at 15 Hz the short line forecast worse than the 8).
inline int line_samples(const HarmonicForecastConfig& cfg, const HarmonicForecastState& s) {
  int n = s.count < kHarmonicLineWindow ? s.count : kHarmonicLineWindow;
  if (cfg.line_span > 0.0f) {
    int k = 1;
    while (k < n && s.age[k] - s.age[0] <= cfg.line_span) ++k;
    if (k >= kHarmonicLineMinSamples && k < n) n = k;
  }
  return n;
}

// The line over the newest n (line_samples()): model 1, or model 1 holding the sample if only
// one.
inline void fit_line(const HarmonicForecastState& s, int n, HarmonicFit* f) {
  *f = HarmonicFit{};  // all coefficients 0: hold the newest sample (offset 0)
  f->model = 1;
  float res;
  float coef[3][4];
  if (n >= 2 && solve(line_sums(s, n), nullptr, 0.0f, coef, &res))
    for (int a = 0; a < 3; ++a)
      for (int r = 0; r < 4; ++r) f->coef[a][r] = coef[a][r];
}

inline bool plausible(const HarmonicFit& f, const HarmonicForecastConfig& cfg) {
  const float m2 = cfg.max_amplitude * cfg.max_amplitude;
  for (int a = 0; a < 3; ++a)
    if (!(f.coef[a][2] * f.coef[a][2] + f.coef[a][3] * f.coef[a][3] <= m2)) return false;
  return f.axial[2] * f.axial[2] + f.axial[3] * f.axial[3] <= m2;
}

// The grid's best rate by residual over the newest n samples; false if no rate is solvable. The
// grid only brackets the rate (the fits that are kept are direct ones at and around it), so each
// sample's cos and sin step from one rate to the next by the angle-addition rotation (two
// det_sin_cos per sample instead of one per sample and rate; ~1e-6 off after 100 steps).
inline bool grid_best_rate(const HarmonicForecastState& s, const HarmonicForecastConfig& cfg,
                           const LineSums& line, int n, float step, float* centre) {
  float c[kHarmonicMaxWindow], sn[kHarmonicMaxWindow], cd[kHarmonicMaxWindow],
      sd[kHarmonicMaxWindow];
  for (int k = 0; k < n; ++k) {
    const float t = -s.age[k];
    det_sin_cos(cfg.min_rate * t, &sn[k], &c[k]);
    det_sin_cos(step * t, &sd[k], &cd[k]);
  }
  bool found = false;
  float grid_res = 0.0f;
  for (int i = 0; i < kHarmonicMaxRates; ++i) {
    const float w = cfg.min_rate + static_cast<float>(i) * step;
    if (w > cfg.max_rate) break;
    const RateSums rate = rate_sums(s, n, c, sn);
    float coef[3][4], res;
    if (solve(line, &rate, cfg.ridge, coef, &res) && (!found || res < grid_res)) {
      found = true;
      grid_res = res;
      *centre = w;
    }
    for (int k = 0; k < n; ++k) {
      const float c_next = c[k] * cd[k] - sn[k] * sd[k];
      sn[k] = sn[k] * cd[k] + c[k] * sd[k];
      c[k] = c_next;
    }
  }
  return found;
}

// The axial term of the harmonic f (relative coefficients) over the same n samples: the normal of
// the plane of a and b, then a 4 x 4 least squares along it; none (w_axial 0) when a and b are
// near parallel (within 30 degrees: no plane to speak of) or the system is singular.
inline void fit_axial(const HarmonicForecastState& s, const HarmonicForecastConfig& cfg, int n,
                      const float* hint, HarmonicFit* f) {
  f->w_axial = 0.0f;
  for (int k = 0; k < 3; ++k) f->normal[k] = 0.0f;
  for (int i = 0; i < 4; ++i) f->axial[i] = 0.0f;
  if (!(cfg.axial_ratio > 0.0f)) return;
  const float a[3] = {f->coef[0][2], f->coef[1][2], f->coef[2][2]};
  const float b[3] = {f->coef[0][3], f->coef[1][3], f->coef[2][3]};
  float nrm[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  const float nn = (nrm[0] * nrm[0] + nrm[1] * nrm[1]) + nrm[2] * nrm[2];
  const float aa = (a[0] * a[0] + a[1] * a[1]) + a[2] * a[2];
  const float bb = (b[0] * b[0] + b[1] * b[1]) + b[2] * b[2];
  if (!(nn > 0.25f * (aa * bb)) || !(nn > 1e-12f)) return;  // sin^2 of the angle > 1/4
  const float inv = 1.0f / std::sqrt(nn);
  for (int k = 0; k < 3; ++k) nrm[k] = nrm[k] * inv;
  const float wa = cfg.axial_ratio * f->w;
  // Normal equations on {1, t, cos wa t, sin wa t} of z = n . offset.
  float A[4][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}};
  float r[4] = {0, 0, 0, 0};
  for (int k = 0; k < n; ++k) {
    const float t = -s.age[k];
    float phi[4] = {1.0f, t, 0.0f, 0.0f};
    det_sin_cos(wa * t, &phi[3], &phi[2]);
    const float z = (s.offset[k][0] * nrm[0] + s.offset[k][1] * nrm[1]) + s.offset[k][2] * nrm[2];
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) A[i][j] = A[i][j] + phi[i] * phi[j];
      r[i] = r[i] + phi[i] * z;
    }
  }
  if (hint && cfg.centre_weight > 0.0f) {  // the axial centre ~ the hint's height along n
    const float zc = ((hint[0] - s.centre[0][0]) * nrm[0] + (hint[1] - s.centre[0][1]) * nrm[1]) +
                     (hint[2] - s.centre[0][2]) * nrm[2];
    A[0][0] = A[0][0] + cfg.centre_weight;
    r[0] = r[0] + cfg.centre_weight * zc;
  }
  A[2][2] = A[2][2] + cfg.axial_ridge;
  A[3][3] = A[3][3] + cfg.axial_ridge;
  float L[4][4], x[4];
  if (!cholesky(A, 4, L)) return;
  cholesky_solve(L, 4, r, x);
  for (int i = 0; i < 4; ++i)
    if (!is_finite(x[i])) return;
  for (int k = 0; k < 3; ++k) f->normal[k] = nrm[k];
  for (int i = 0; i < 4; ++i) f->axial[i] = x[i];
  f->w_axial = wa;
}

// The harmonic over the newest cfg.window samples (all if fewer); false if fewer than
// kHarmonicMinWindow (kHarmonicPriorMinWindow with the centre prior: hint given and
// cfg.centre_weight > 0) or singular. The rate's search starts from the grid, or from warm_rate
// when not null (the golden section around it only).
inline bool fit_harmonic(const HarmonicForecastState& s, const HarmonicForecastConfig& cfg,
                         const float* warm_rate, HarmonicFit* best, const float* hint = nullptr) {
  const int window = cfg.window < kHarmonicMinWindow
                         ? kHarmonicMinWindow
                         : (cfg.window > kHarmonicMaxWindow ? kHarmonicMaxWindow : cfg.window);
  int n = s.count;
  if (n > window) n = window;
  const bool prior = hint && cfg.centre_weight > 0.0f;
  if (n < (prior ? kHarmonicPriorMinWindow : kHarmonicMinWindow)) return false;
  LineSums line = line_sums(s, n);
  if (prior) {  // c ~ the hint: centre_weight observations of c alone (of 1 alone in the basis)
    const float w = cfg.centre_weight;
    line.one = line.one + w;
    for (int a = 0; a < 3; ++a) {
      const float rel = hint[a] - s.centre[0][a];
      line.x[a] = line.x[a] + w * rel;
      line.xx = line.xx + w * rel * rel;
    }
  }
  bool have = false;
  float best_res = 0.0f;
  // Fits at rate w, keeps the best; returns the residual (3e38 if singular).
  auto fit_rate = [&](float w) {
    float coef[3][4];
    float res;
    if (!fit_rate_at(s, cfg, line, n, w, coef, &res)) return 3.0e38f;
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
  float centre = 0.0f;
  if (warm_rate) {  // within the grid's range, where the previous fits found it
    centre = *warm_rate < cfg.min_rate ? cfg.min_rate
                                       : (*warm_rate > cfg.max_rate ? cfg.max_rate : *warm_rate);
  } else if (!grid_best_rate(s, cfg, line, n, step, &centre)) {
    return false;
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
  fit_axial(s, cfg, n, prior ? hint : nullptr, best);
  return true;
}

// The model's value at its time t (model 0: the origin).
inline void eval(const HarmonicFit& f, float t, float out[3]) {
  float sn = 0.0f, c = 1.0f;
  if (f.model == 2) det_sin_cos(f.w * t, &sn, &c);
  for (int a = 0; a < 3; ++a) {
    float x = f.coef[a][0] + f.coef[a][1] * t;
    if (f.model == 2) x = (x + f.coef[a][2] * c) + f.coef[a][3] * sn;
    out[a] = x;
  }
  if (f.model == 2 && f.w_axial > 0.0f) {  // the component along the normal, replaced
    float sa = 0.0f, ca = 1.0f;
    det_sin_cos(f.w_axial * t, &sa, &ca);
    const float z = ((f.axial[0] + f.axial[1] * t) + f.axial[2] * ca) + f.axial[3] * sa;
    const float along = (out[0] * f.normal[0] + out[1] * f.normal[1]) + out[2] * f.normal[2];
    for (int a = 0; a < 3; ++a) out[a] = out[a] + (z - along) * f.normal[a];
  }
}

// The fold of the line f (fitted now, age 0) about the hint: the line's foot of the hint and its
// direction; inactive if the line is slower than 0.1 m/s or passes farther than cfg.fold_offset
// from the hint. half is left for fold_half().
inline LineFold line_fold(const HarmonicForecastConfig& cfg, const HarmonicFit& f,
                          const float hint[3]) {
  LineFold fold{0, {0, 0, 0}, {0, 0, 0}, 0.0f};
  const float v[3] = {f.coef[0][1], f.coef[1][1], f.coef[2][1]};
  const float vv = (v[0] * v[0] + v[1] * v[1]) + v[2] * v[2];
  if (!(vv > 0.01f)) return fold;
  const float inv = 1.0f / std::sqrt(vv);
  float d[3], rel[3];
  for (int a = 0; a < 3; ++a) {
    d[a] = v[a] * inv;
    rel[a] = hint[a] - f.coef[a][0];
  }
  const float along = (rel[0] * d[0] + rel[1] * d[1]) + rel[2] * d[2];
  float lateral2 = 0.0f;
  for (int a = 0; a < 3; ++a) {
    fold.origin[a] = f.coef[a][0] + along * d[a];
    fold.dir[a] = d[a];
    const float off = hint[a] - fold.origin[a];
    lateral2 = lateral2 + off * off;
  }
  fold.active = lateral2 <= cfg.fold_offset * cfg.fold_offset ? 1 : 0;
  return fold;
}

// Sample i's coordinate along the fold's line.
inline float fold_coordinate(const LineFold& fold, const HarmonicForecastState& s, int i) {
  float u = 0.0f;
  for (int a = 0; a < 3; ++a) u = u + (s.centre[i][a] - fold.origin[a]) * fold.dir[a];
  return u;
}

// Did the obstacle move along the line at the line's speed (either way: a reversal may lie
// between) over the `window` samples (the line's count, line_samples()) before the line's, or
// over those before them (one of the two holds no reversal: a sweep is longer than twice the
// line's window)? Their speeds by least squares; false with fewer samples. Tells a
// constant-speed sweep from an accelerating one.
inline bool constant_speed(const HarmonicForecastConfig& cfg, const HarmonicForecastState& s,
                           int window, const HarmonicFit& f, const LineFold& fold) {
  const float speed =
      (f.coef[0][1] * fold.dir[0] + f.coef[1][1] * fold.dir[1]) + f.coef[2][1] * fold.dir[2];
  for (int w = 1; w <= 2; ++w) {
    const int first = w * window, last = first + window;
    if (s.count < last) return false;
    float st = 0.0f, su = 0.0f, stt = 0.0f, stu = 0.0f;
    for (int i = first; i < last; ++i) {
      const float t = -s.age[i];
      const float u = fold_coordinate(fold, s, i);
      st = st + t;
      su = su + u;
      stt = stt + t * t;
      stu = stu + t * u;
    }
    const float m = static_cast<float>(window);
    const float den = m * stt - st * st;
    if (!(den > 0.0f)) return false;
    const float before = (m * stu - st * su) / den;
    const float diff = (before < 0.0f ? -before : before) - speed;
    if ((diff < 0.0f ? -diff : diff) <= cfg.fold_speed_tolerance * speed + cfg.fold_speed_slack)
      return true;
  }
  return false;
}

// The half-length: fold_min, or the farthest held sample from the foot if farther.
inline float fold_half(const HarmonicForecastConfig& cfg, const HarmonicForecastState& s,
                       const LineFold& fold) {
  float half = cfg.fold_min;
  for (int i = 0; i < s.count; ++i) {
    const float u = fold_coordinate(fold, s, i);
    const float au = u < 0.0f ? -u : u;
    if (au > half) half = au;
  }
  return half;
}

// x folded along the fold's line into [-half, half]: up to four reflections (a forecast within
// the planner's horizon needs at most two), then clamped, for any forecast time.
inline void apply_fold(const LineFold& fold, float x[3]) {
  float u = 0.0f;
  for (int a = 0; a < 3; ++a) u = u + (x[a] - fold.origin[a]) * fold.dir[a];
  float folded = u;
  for (int r = 0; r < 4; ++r) {
    if (folded > fold.half) folded = 2.0f * fold.half - folded;
    if (folded < -fold.half) folded = -2.0f * fold.half - folded;
  }
  folded = folded > fold.half ? fold.half : (folded < -fold.half ? -fold.half : folded);
  const float shift = folded - u;
  for (int a = 0; a < 3; ++a) x[a] = x[a] + shift * fold.dir[a];
}

}  // namespace harmonic_forecast_detail

// One cycle: every sample and fit ages by dt; a measurement that arrived (is_new), captured `age` s
// ago, is appended (a non-finite one, or one older than the newest held, is skipped: the caller
// decides whether a gap means reset) and the models are fitted (see the top of the file).
// Uniform, fresh sampling (the `ideal` perception): age 0, one arrival every cycle.
// hint: the target (the centre of the fold and of the prior; null: neither).
inline void harmonic_forecast_add(const HarmonicForecastConfig& cfg, HarmonicForecastState* s,
                                  const float centre[3], float dt, float age = 0.0f,
                                  bool is_new = true, const float* hint = nullptr) {
  using namespace harmonic_forecast_detail;
  for (int i = 0; i < kHarmonicHistory; ++i) s->age[i] = s->age[i] + dt;
  for (int i = 0; i <= kHarmonicBacktest; ++i) {
    s->line[i].age = s->line[i].age + dt;
    s->harmonic[i].age = s->harmonic[i].age + dt;
  }
  s->chosen.age = s->chosen.age + dt;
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

  // This arrival's fits, absolute; the older ones move down.
  for (int i = kHarmonicBacktest; i > 0; --i) {
    s->line[i] = s->line[i - 1];
    s->harmonic[i] = s->harmonic[i - 1];
  }
  const int line_n = line_samples(cfg, *s);  // the line's samples, also the speed test's windows
  fit_line(*s, line_n, &s->line[0]);
  HarmonicFit& harm = s->harmonic[0];
  const bool warm = s->warm_arrivals > 0 && s->harmonic[1].model == 2;
  s->warm_arrivals = warm ? s->warm_arrivals - 1 : cfg.grid_every - 1;
  if (!(fit_harmonic(*s, cfg, warm ? &s->harmonic[1].w : nullptr, &harm, hint) &&
        plausible(harm, cfg)))
    harm = HarmonicFit{};
  HarmonicFit* fitted[2] = {&s->line[0], &harm};
  for (HarmonicFit* f : fitted) {
    if (f->model != 0)
      for (int a = 0; a < 3; ++a) f->coef[a][0] = f->coef[a][0] + s->centre[0][a];
    if (f->w_axial > 0.0f)
      f->axial[0] =
          f->axial[0] + ((f->normal[0] * s->centre[0][0] + f->normal[1] * s->centre[0][1]) +
                         f->normal[2] * s->centre[0][2]);
    f->age = 0.0f;
  }

  // The line's fold through the hint, while the obstacle has moved at constant speed (or did so
  // within the last fold_memory arrivals: a reversal slows the line's fit for a few).
  LineFold fold{0, {0, 0, 0}, {0, 0, 0}, 0.0f};
  if (cfg.fold_min > 0.0f && hint) {
    fold = line_fold(cfg, s->line[0], hint);
    if (fold.active) {
      if (constant_speed(cfg, *s, line_n, s->line[0], fold)) {
        s->fold_memory = cfg.fold_memory;
      } else if (s->fold_memory > 0) {
        s->fold_memory = s->fold_memory - 1;
      } else {
        fold.active = 0;
      }
    }
    if (fold.active) fold.half = fold_half(cfg, *s, fold);
  }

  // Back-test: which of the fits made kHarmonicBacktest arrivals ago (without the newest
  // samples) forecast the newest samples better? Without both of those (the harmonic's first
  // arrivals, or an implausible one then), the newest pair held, down to cfg.min_backtest
  // arrivals ago; a line forecasts until then. (Folding the old line here too was tried: more
  // collisions, docs/safety_filter.md.)
  const int shallowest = cfg.min_backtest < 1 ? 1 : cfg.min_backtest;
  int depth = kHarmonicBacktest;
  while (depth > shallowest && !(s->harmonic[depth].model == 2 && s->line[depth].model == 1))
    --depth;
  s->chosen = s->line[0];
  const HarmonicFit& line_bt = s->line[depth];
  const HarmonicFit& harm_bt = s->harmonic[depth];
  if (harm.model == 2 && harm_bt.model == 2 && line_bt.model == 1) {
    float err_line = 0.0f, err_harm = 0.0f;
    for (int i = depth - 1; i >= 0; --i) {
      float pl[3], ph[3];
      eval(line_bt, -s->age[i] + line_bt.age, pl);
      eval(harm_bt, -s->age[i] + harm_bt.age, ph);
      for (int a = 0; a < 3; ++a) {
        err_line = err_line + (pl[a] - s->centre[i][a]) * (pl[a] - s->centre[i][a]);
        err_harm = err_harm + (ph[a] - s->centre[i][a]) * (ph[a] - s->centre[i][a]);
      }
    }
    if (err_harm < err_line) s->chosen = harm;
  }

  s->fold = s->chosen.model == 1 ? fold : LineFold{0, {0, 0, 0}, {0, 0, 0}, 0.0f};
}

// The forecast centre `tau` seconds from now (no measurement yet: the origin).
inline void harmonic_forecast_at(const HarmonicForecastState& s, float tau, float out[3]) {
  harmonic_forecast_detail::eval(s.chosen, tau + s.chosen.age, out);
  if (s.fold.active) harmonic_forecast_detail::apply_fold(s.fold, out);
}

}  // namespace evade
EVADE_STRICT_FP_END
