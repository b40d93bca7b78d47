// Perturbation: the smooth offset added to the nominal obstacle path (shared/benchmark.md,
// "Perturbation and noise"). Per axis, first-order low-pass filtered Gaussian noise, i.e. an
// Ornstein-Uhlenbeck process with time constant tau and stationary standard deviation sigma.
//
// It is discretised exactly at the step dt, x' = a x + sqrt(1 - a^2) sigma n with a = exp(-dt/tau),
// so its statistics do not depend on dt, and it starts from its stationary distribution
// (x0 ~ N(0, sigma^2)) so the first steps of an episode are no calmer than the later ones.
#pragma once

#include "evade/runtime/benchmark_spec.hpp"
#include "sim/rng.hpp"

namespace evade {

class Perturbation {
 public:
  // Takes its own random stream; draws the initial offset at once.
  explicit Perturbation(Rng rng, double dt = spec::kControlDt, double tau = spec::kPerturbationTau,
                        double stddev = spec::kPerturbationStd);

  // Current offset per world axis [m].
  const double* offset() const { return offset_; }
  // Advances the offset by one step dt.
  void step();

  double dt() const { return dt_; }
  // Per-step decay factor a = exp(-dt / tau).
  double decay() const { return decay_; }

 private:
  Rng rng_;
  double dt_;
  double decay_;
  double innovation_std_;  // sqrt(1 - a^2) sigma
  double offset_[3];
};

}  // namespace evade
