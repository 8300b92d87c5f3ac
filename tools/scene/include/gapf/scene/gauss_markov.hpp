#pragma once
// Seeded drifting noise: a first-order Gauss-Markov process,
//   x_{k+1} = a x_k + sqrt(1 - a^2) sigma n_k,  a = exp(-dt / tau),  x_0 ~ N(0, sigma^2),
// stationary with standard deviation sigma and correlation time tau (tau = 0: independent draws).
// GNSS and compass errors drift rather than jump per frame; the real-scale sample and the
// uncertainty tests draw their telemetry noise from it.
#include <cmath>
#include <random>

namespace gapf::scene {

class GaussMarkov {
 public:
  GaussMarkov(double sigma, double tau_s, double dt_s, std::mt19937_64& rng)
      : sigma_(sigma), a_(tau_s > 0 ? std::exp(-dt_s / tau_s) : 0.0), rng_(rng) {
    x_ = sigma_ * n_(rng_);
  }
  double next() {
    const double v = x_;
    x_ = a_ * x_ + std::sqrt(1.0 - a_ * a_) * sigma_ * n_(rng_);
    return v;
  }

 private:
  double sigma_, a_, x_ = 0.0;
  std::mt19937_64& rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
};

}  // namespace gapf::scene
