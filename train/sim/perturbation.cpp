#include "sim/perturbation.hpp"

#include <cmath>

namespace evade {

Perturbation::Perturbation(Rng rng, double dt, double tau, double stddev)
    : rng_(rng),
      dt_(dt),
      decay_(std::exp(-dt / tau)),
      innovation_std_(std::sqrt(1.0 - decay_ * decay_) * stddev) {
  for (double& x : offset_) x = stddev * rng_.normal();
}

void Perturbation::step() {
  for (double& x : offset_) x = decay_ * x + innovation_std_ * rng_.normal();
}

}  // namespace evade
