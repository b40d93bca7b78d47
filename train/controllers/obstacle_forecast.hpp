// ObstacleForecast: the obstacle's future centre forecast from its observed centres only (no
// privileged knowledge), for the oracle's `obstacle=observed` mode (docs/oracle.md): how much of
// the oracle's look-ahead survives when the future path must be predicted from measurements, as
// any product controller would have to.
//
// Two models are fitted by least squares to the newest samples (one every control period, the
// newest at time 0):
//   line      x(t) = p + v t over the last kLineWindow samples (constant velocity);
//   harmonic  x(t) = c + d t + a cos(w t) + b sin(w t) over the last `window` samples, with one
//             angular rate w for all three axes chosen on a grid (kMinRate..kMaxRate) and refined
//             by a golden-section search, by the residual: circles, ellipses and helices (whose
//             axial oscillation it approximates), and straight segments (a, b small).
// Which one forecasts is decided by a back-test: both are fitted without the newest kBacktest
// samples and the one whose forecast of those samples was closer is refitted on all of them.
// Double precision, heap-free after construction; a training-side tool, not runtime code.
#pragma once

#include <array>
#include <vector>

namespace evade {

class ObstacleForecast {
 public:
  static constexpr int kLineWindow = 8;
  static constexpr int kBacktest = 3;
  static constexpr double kMinRate = 1.0;   // [rad/s]
  static constexpr double kMaxRate = 27.0;  // [rad/s], above the benchmark's 8 pi
  static constexpr double kRateStep = 0.25;

  // window: samples of the harmonic fit (at least 8); dt: sample period [s].
  ObstacleForecast(int window, double dt);
  void reset();
  // Appends the newest observed centre (non-finite samples are skipped).
  void add(const double centre[3]);
  int samples() const { return static_cast<int>(history_.size()); }
  // Forecast centre `tau` seconds after the newest sample (tau >= 0). Call after add().
  void predict(double tau, double out[3]) const;
  // True if the harmonic model was chosen at the last add().
  bool harmonic() const { return use_harmonic_; }

 private:
  struct Fit {
    bool ok = false;
    double w = 0.0;
    double coef[3][4] = {};  // per axis: line p, v (2 used) or harmonic c, d, a, b
    double t0 = 0.0;         // time of the newest sample used, relative to the newest overall
  };
  // Fits over samples [first, last] (indices into history_, last = newest used).
  Fit fit_line(int first, int last) const;
  Fit fit_harmonic(int first, int last) const;
  // Least squares over samples [first, last] on the first `terms` of {1, t, cos wt, sin wt}
  // (2: the line, 4: the harmonic, with the amplitude ridge); false if singular.
  bool fit_at(int first, int last, int terms, double w, Fit* f, double* residual) const;
  static void eval(const Fit& f, bool harmonic, double t, double out[3]);
  static bool plausible(const Fit& f);
  void refit();

  int window_;
  double dt_;
  std::vector<std::array<double, 3>> history_;  // oldest first, at most window_ + kBacktest
  Fit line_, harm_;
  bool use_harmonic_ = false;
};

}  // namespace evade
