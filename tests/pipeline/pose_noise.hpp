#pragma once
// Seeded telemetry noise for the uncertainty tests: per axis a first-order Gauss-Markov process
// (stationary sigma, correlation time tau), as GNSS and compass errors drift rather than jump per
// frame. tau = 0 gives independent draws per frame.
#include <cmath>
#include <random>

namespace gapf::testing {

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

// Horizontal position (east, north) and heading errors of one flight.
struct PoseNoiseDraw {
  PoseNoiseDraw(std::uint64_t seed, double gps_sigma_m, double heading_sigma_deg, double tau_s, double dt_s)
      : rng(seed), e(gps_sigma_m, tau_s, dt_s, rng), n(gps_sigma_m, tau_s, dt_s, rng), h(heading_sigma_deg, tau_s, dt_s, rng) {}
  std::mt19937_64 rng;
  GaussMarkov e, n, h;
};

}  // namespace gapf::testing
