#pragma once
// Brute force over a voxel list, for the voxel-world tests (test_voxel_world*.cpp): the distance
// to the union of the voxel cubes, seeded sample points, scratch folders.
#include "gapf/world/voxel_world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <tuple>

namespace gapf::testing {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Key = std::tuple<int, int, int>;
inline Key key(const Eigen::Vector3i& v) { return {v.x(), v.y(), v.z()}; }

// Distance from p to the cube of voxel v (0 inside).
inline double cubeDistance(const Vec3& p, const Eigen::Vector3i& v, double res) {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double lo = v[a] * res, hi = (v[a] + 1) * res;
    const double g = p[a] < lo ? lo - p[a] : (p[a] > hi ? p[a] - hi : 0.0);
    d2 += g * g;
  }
  return std::sqrt(d2);
}

// Min over the voxels (0 inside one, infinity for none).
inline double bruteUnsigned(const Vec3& p, const std::set<Key>& occupied, double res) {
  double out = kInf;
  for (const auto& [x, y, z] : occupied) out = std::min(out, cubeDistance(p, Eigen::Vector3i(x, y, z), res));
  return out;
}

inline Vec3 uniformIn(std::mt19937_64& rng, const gapf::Aabb& box) {
  Vec3 p;
  for (int a = 0; a < 3; ++a) p[a] = std::uniform_real_distribution<double>(box.min[a], box.max[a])(rng);
  return p;
}

inline std::filesystem::path freshDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// w.clearance(p) against the brute-force distance `brute`: infinite beyond the horizon, exact
// within it, <= 0 inside. Returns which of those three it was, for the callers' counts.
enum class BruteRange { Far, Near, Inside };
inline BruteRange expectClearanceAsBrute(const world::VoxelWorld& w, const Vec3& p, double brute) {
  const double c = w.clearance(p);
  if (brute > w.horizon()) {
    EXPECT_EQ(c, kInf) << p.transpose();
    return BruteRange::Far;
  }
  if (brute > 0.0) {
    EXPECT_NEAR(c, brute, 1e-9) << p.transpose();
    return BruteRange::Near;
  }
  EXPECT_LE(c, 0.0) << p.transpose();
  return BruteRange::Inside;
}

}  // namespace gapf::testing
