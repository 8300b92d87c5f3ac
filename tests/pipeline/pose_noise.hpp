#pragma once
// Seeded telemetry noise for the uncertainty tests: per axis a first-order Gauss-Markov process
// (stationary sigma, correlation time tau), as GNSS and compass errors drift rather than jump per
// frame. tau = 0 gives independent draws per frame.
#include "gapf/scene/gauss_markov.hpp"

#include <cstdint>
#include <random>

namespace gapf::testing {

using scene::GaussMarkov;

// Horizontal position (east, north) and heading errors of one flight.
struct PoseNoiseDraw {
  PoseNoiseDraw(std::uint64_t seed, double gps_sigma_m, double heading_sigma_deg, double tau_s, double dt_s)
      : rng(seed), e(gps_sigma_m, tau_s, dt_s, rng), n(gps_sigma_m, tau_s, dt_s, rng), h(heading_sigma_deg, tau_s, dt_s, rng) {}
  std::mt19937_64 rng;
  GaussMarkov e, n, h;
};

}  // namespace gapf::testing
