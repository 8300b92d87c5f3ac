#pragma once
// A seeded square world of primitive obstacles for scale runs: `count` trees (crowns), poles,
// signs and buildings (one quarter each, in that rotation) scattered over [20, size - 20]^2.
// One generator for the kilometre-map test (tests/mapping) and gapf-bench-map, so that the test
// checks the kind of world the benchmark measures.
#include "gapf/common/obstacle.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gapf::scene {

// Ids are id_prefix + index. Same arguments -> the same obstacles.
std::vector<gapf::Obstacle> scatterWorld(int count, double size, std::uint64_t seed, const std::string& id_prefix);

}  // namespace gapf::scene
