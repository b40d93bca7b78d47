#include "controllers/obstacle_forecast.hpp"

#include <algorithm>
#include <cmath>

namespace evade {

namespace {

constexpr int kMinHarmonicSamples = 8;
// Ridge on the harmonic amplitudes [per m^2]: a slow rate over a short window makes cos and sin
// nearly collinear with 1 and t; without it the fit trades huge cancelling amplitudes for noise.
constexpr double kAmplitudeRidge = 1e-4;

// Solves the symmetric positive definite 4x4 system A x = b (Cholesky); false if singular.
bool solve4(double A[4][4], const double b[3][4], double x[3][4], int n) {
  double L[4][4] = {};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = A[i][j];
      for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      if (i == j) {
        if (!(s > 0.0)) return false;
        L[i][i] = std::sqrt(s);
      } else {
        L[i][j] = s / L[j][j];
      }
    }
  }
  for (int a = 0; a < 3; ++a) {
    double y[4];
    for (int i = 0; i < n; ++i) {
      double s = b[a][i];
      for (int k = 0; k < i; ++k) s -= L[i][k] * y[k];
      y[i] = s / L[i][i];
    }
    for (int i = n - 1; i >= 0; --i) {
      double s = y[i];
      for (int k = i + 1; k < n; ++k) s -= L[k][i] * x[a][k];
      x[a][i] = s / L[i][i];
    }
  }
  return true;
}

// A harmonic fit is plausible if its amplitude on every axis is at most this [m]: the
// benchmark's paths are at most ~0.3 m from their centre; a short, noisy window otherwise fits
// large cancelling terms that extrapolate wildly.
constexpr double kMaxAmplitude = 1.0;

}  // namespace

bool ObstacleForecast::plausible(const Fit& f) {
  if (!f.ok) return false;
  for (int a = 0; a < 3; ++a)
    if (!(std::hypot(f.coef[a][2], f.coef[a][3]) <= kMaxAmplitude)) return false;
  return true;
}

ObstacleForecast::ObstacleForecast(int window, double dt)
    : window_(std::max(window, kMinHarmonicSamples)), dt_(dt) {
  history_.reserve(static_cast<size_t>(window_ + kBacktest + 1));
}

void ObstacleForecast::reset() {
  history_.clear();
  line_ = harm_ = Fit{};
  use_harmonic_ = false;
}

void ObstacleForecast::add(const double centre[3]) {
  if (!(std::isfinite(centre[0]) && std::isfinite(centre[1]) && std::isfinite(centre[2]))) return;
  if (static_cast<int>(history_.size()) == window_ + kBacktest) history_.erase(history_.begin());
  history_.push_back({centre[0], centre[1], centre[2]});
  refit();
}

ObstacleForecast::Fit ObstacleForecast::fit_line(int first, int last) const {
  first = std::max(first, last - kLineWindow + 1);
  if (last < first) return Fit{};
  Fit f;
  if (last == first) {
    f.ok = true;
    for (int a = 0; a < 3; ++a) f.coef[a][0] = history_[static_cast<size_t>(last)][a];
    return f;
  }
  double residual;
  fit_at(first, last, 2, 0.0, &f, &residual);
  return f;
}

bool ObstacleForecast::fit_at(int first, int last, int terms, double w, Fit* f,
                              double* residual) const {
  const int n = static_cast<int>(history_.size());
  double A[4][4] = {}, b[3][4] = {}, x[3][4] = {};
  double xx = 0.0;
  for (int i = first; i <= last; ++i) {
    const std::array<double, 3>& c = history_[static_cast<size_t>(i)];
    const double t = (i - (n - 1)) * dt_;
    const double phi[4] = {1.0, t, terms > 2 ? std::cos(w * t) : 0.0,
                           terms > 2 ? std::sin(w * t) : 0.0};
    for (int r = 0; r < terms; ++r) {
      for (int col = 0; col < terms; ++col) A[r][col] += phi[r] * phi[col];
      for (int a = 0; a < 3; ++a) b[a][r] += phi[r] * c[a];
    }
    for (int a = 0; a < 3; ++a) xx += c[a] * c[a];
  }
  if (terms > 2) {
    A[2][2] += kAmplitudeRidge;
    A[3][3] += kAmplitudeRidge;
  }
  if (!solve4(A, b, x, terms)) return false;
  // Residual of the (ridge) least-squares fit: |X|^2 - sum_a x_a . b_a.
  *residual = xx;
  for (int a = 0; a < 3; ++a)
    for (int r = 0; r < terms; ++r) *residual -= x[a][r] * b[a][r];
  *f = Fit{};
  f->ok = true;
  f->w = w;
  for (int a = 0; a < 3; ++a)
    for (int r = 0; r < terms; ++r) f->coef[a][r] = x[a][r];
  return true;
}

ObstacleForecast::Fit ObstacleForecast::fit_harmonic(int first, int last) const {
  Fit best;
  first = std::max(first, last - window_ + 1);
  if (last - first + 1 < kMinHarmonicSamples) return best;
  // The grid, then a golden-section search within one grid step of its best rate (the rate is
  // continuous: a grid alone leaves a phase error that grows along the forecast).
  double best_residual = 0.0;
  for (double w = kMinRate; w <= kMaxRate + 1e-9; w += kRateStep) {
    Fit f;
    double r;
    if (fit_at(first, last, 4, w, &f, &r) && (!best.ok || r < best_residual)) {
      best = f;
      best_residual = r;
    }
  }
  if (!best.ok) return best;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = best.w - kRateStep, hi = best.w + kRateStep;
  for (int it = 0; it < 16; ++it) {
    const double w1 = hi - g * (hi - lo), w2 = lo + g * (hi - lo);
    Fit f1, f2;
    double r1 = 1e300, r2 = 1e300;
    fit_at(first, last, 4, w1, &f1, &r1);
    fit_at(first, last, 4, w2, &f2, &r2);
    if (r1 < r2) {
      hi = w2;
    } else {
      lo = w1;
    }
    if (r1 < best_residual) {
      best = f1;
      best_residual = r1;
    }
    if (r2 < best_residual) {
      best = f2;
      best_residual = r2;
    }
  }
  return best;
}

void ObstacleForecast::eval(const Fit& f, bool harmonic, double t, double out[3]) {
  for (int a = 0; a < 3; ++a) {
    out[a] = f.coef[a][0] + f.coef[a][1] * t;
    if (harmonic) out[a] += f.coef[a][2] * std::cos(f.w * t) + f.coef[a][3] * std::sin(f.w * t);
  }
}

void ObstacleForecast::refit() {
  const int n = static_cast<int>(history_.size());
  use_harmonic_ = false;
  line_ = fit_line(0, n - 1);
  if (n < kMinHarmonicSamples + kBacktest) return;
  // Back-test: fitted without the newest kBacktest samples, which model forecast them better?
  const int last = n - 1 - kBacktest;
  const Fit line_bt = fit_line(0, last), harm_bt = fit_harmonic(0, last);
  if (!plausible(harm_bt)) return;
  double err_line = 0.0, err_harm = 0.0;
  for (int i = last + 1; i < n; ++i) {
    const double t = (i - (n - 1)) * dt_;
    double pl[3], ph[3];
    eval(line_bt, false, t, pl);
    eval(harm_bt, true, t, ph);
    for (int a = 0; a < 3; ++a) {
      const double x = history_[static_cast<size_t>(i)][a];
      err_line += (pl[a] - x) * (pl[a] - x);
      err_harm += (ph[a] - x) * (ph[a] - x);
    }
  }
  if (!(err_harm < err_line)) return;
  harm_ = fit_harmonic(0, n - 1);
  use_harmonic_ = plausible(harm_);
}

void ObstacleForecast::predict(double tau, double out[3]) const {
  if (history_.empty()) {
    out[0] = out[1] = out[2] = 0.0;
    return;
  }
  const Fit& f = use_harmonic_ ? harm_ : line_;
  if (!f.ok) {  // a degenerate line fit: hold the newest sample
    for (int a = 0; a < 3; ++a) out[a] = history_.back()[a];
    return;
  }
  eval(f, use_harmonic_, tau, out);
}

}  // namespace evade
