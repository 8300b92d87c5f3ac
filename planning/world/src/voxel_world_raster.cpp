// VoxelWorld's rasterisation: voxel lists, Moving AI maps and primitive obstacles onto the grid
// (README-voxel.md "Rasterising primitives").
#include "voxel_world_impl.hpp"

#include "gapf/common/log.hpp"
#include "gapf/world/movingai.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace gapf::world {
namespace fs = std::filesystem;
using namespace voxel_detail;

namespace {

bool cubeMeetsObstacle(const Obstacle& o, const Vec3& cmin, const Vec3& cmax) {
  // Interior overlap (strict), so a voxel that only touches an obstacle stays free; the closed
  // union of the occupied cubes still contains the obstacle.
  switch (o.shape) {
    case Shape::Sphere: {
      double d2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double g = axisGap(o.p_W[a], cmin[a], cmax[a]);
        d2 += g * g;
      }
      return d2 < o.radius * o.radius;
    }
    case Shape::Column: {
      if (!(o.p_W.z() < cmax.z() && o.p_W.z() + o.height > cmin.z())) return false;
      const double gx = axisGap(o.p_W.x(), cmin.x(), cmax.x());
      const double gy = axisGap(o.p_W.y(), cmin.y(), cmax.y());
      return gx * gx + gy * gy < o.radius * o.radius;
    }
    case Shape::Box:
      for (int a = 0; a < 3; ++a)
        if (!(o.p_W[a] - o.half_extents[a] < cmax[a] && o.p_W[a] + o.half_extents[a] > cmin[a])) return false;
      return true;
  }
  return false;
}

// True when the cube lies inside the obstacle's closure, so that every voxel of the cube meets
// its interior (a whole brick can then be filled at once).
bool cubeInsideObstacle(const Obstacle& o, const Vec3& cmin, const Vec3& cmax) {
  auto far2 = [&](int a) {
    const double g = std::max(std::abs(o.p_W[a] - cmin[a]), std::abs(o.p_W[a] - cmax[a]));
    return g * g;
  };
  switch (o.shape) {
    case Shape::Sphere: return far2(0) + far2(1) + far2(2) < o.radius * o.radius;
    case Shape::Column:
      return cmin.z() >= o.p_W.z() && cmax.z() <= o.p_W.z() + o.height && far2(0) + far2(1) < o.radius * o.radius;
    case Shape::Box:
      for (int a = 0; a < 3; ++a)
        if (!(cmin[a] >= o.p_W[a] - o.half_extents[a] && cmax[a] <= o.p_W[a] + o.half_extents[a])) return false;
      return true;
  }
  return false;
}

}  // namespace

VoxelWorld VoxelWorld::fromVoxels(const std::vector<Eigen::Vector3i>& occupied, const Aabb& bounds,
                                  const VoxelWorldConfig& config) {
  auto w = makeGrid(config, bounds);
  std::map<std::pair<int, double>, std::uint16_t> lookup;
  const std::uint16_t k = w->paletteIndex({config.default_class, config.default_confidence, 0.0}, lookup);
  for (const Eigen::Vector3i& v : occupied) {
    const Eigen::Vector3i l = v - w->lo;
    if (!w->inGrid(l))
      throw std::invalid_argument(fmt::format("voxel world: voxel ({}, {}, {}) lies outside the bounds' grid", v.x(),
                                              v.y(), v.z()));
    w->setCell(l, k);
  }
  finish(*w);
  return VoxelWorld(std::move(w));
}

VoxelWorld VoxelWorld::fromMovingAiMap(const MovingAiMap& map, const VoxelWorldConfig& config) {
  config.validate();
  const Aabb bounds{Vec3::Zero(), map.size.cast<double>() * config.resolution};
  return fromVoxels(map.blocked, bounds, config);
}

VoxelWorld VoxelWorld::fromMovingAi(const fs::path& map3d, const VoxelWorldConfig& config) {
  return fromMovingAiMap(loadMovingAiMap(map3d), config);
}

VoxelWorld VoxelWorld::fromObstacles(const std::vector<Obstacle>& obstacles, const Aabb& bounds,
                                     const VoxelWorldConfig& config) {
  auto w = makeGrid(config, bounds);
  std::map<std::pair<int, double>, std::uint16_t> lookup;
  const Eigen::Vector3i o_q = w->lo - w->shift;  // global index of storage cell 0
  auto qmin = [&](int axis, int q) { return static_cast<double>(o_q[axis] + q) * w->res; };
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    try {
      validate(o);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("obstacle " + std::to_string(i) + (o.id.empty() ? "" : " (" + o.id + ")") + ": " + e.what());
    }
    const std::uint16_t k = w->paletteIndex({o.cls, o.confidence, threatDistance(o.cls, o.confidence, config.threat)}, lookup);
    const double rho = w->palette[k - 1u].rho;
    // Overlaps keep the most cautious obstacle: the largest threat distance.
    auto wins = [&](std::uint16_t c) { return c == 0 || w->palette[c - 1u].rho < rho; };
    const Aabb ob = o.bounds();
    const Eigen::Vector3i a = w->localIndex(ob.min).cwiseMax(0);
    const Eigen::Vector3i b = w->localIndex(ob.max).cwiseMin(w->n - Eigen::Vector3i::Ones());
    if ((a.array() > b.array()).any()) continue;
    const Eigen::Vector3i qa = a + w->shift, qb = b + w->shift;
    for (int bx = qa.x() / kBrick; bx <= qb.x() / kBrick; ++bx)
      for (int by = qa.y() / kBrick; by <= qb.y() / kBrick; ++by)
        for (int bz = qa.z() / kBrick; bz <= qb.z() / kBrick; ++bz) {
          const Eigen::Vector3i q0(bx * kBrick, by * kBrick, bz * kBrick);
          const std::uint32_t e = w->brickEntry(bx, by, bz);
          const Vec3 bmin(qmin(0, q0.x()), qmin(1, q0.y()), qmin(2, q0.z()));
          const Vec3 bmax(qmin(0, q0.x() + kBrick), qmin(1, q0.y() + kBrick), qmin(2, q0.z() + kBrick));
          if (!cubeMeetsObstacle(o, bmin, bmax)) continue;
          if ((e == 0 || w->slot_uniform[e - 1]) && w->brickInGrid(bx, by, bz) && cubeInsideObstacle(o, bmin, bmax)) {
            if (wins(e == 0 ? std::uint16_t{0} : w->brickCells(e)[0])) w->setBrickUniform(bx, by, bz, k);
            continue;
          }
          std::uint16_t* cells = nullptr;
          for (int x = std::max(q0.x(), qa.x()); x < q0.x() + kBrick && x <= qb.x(); ++x)
            for (int y = std::max(q0.y(), qa.y()); y < q0.y() + kBrick && y <= qb.y(); ++y)
              for (int z = std::max(q0.z(), qa.z()); z < q0.z() + kBrick && z <= qb.z(); ++z) {
                const Vec3 cmin(qmin(0, x), qmin(1, y), qmin(2, z));
                const Vec3 cmax(qmin(0, x + 1), qmin(1, y + 1), qmin(2, z + 1));
                if (!cubeMeetsObstacle(o, cmin, cmax)) continue;
                const int ci = cellInBrick(x, y, z);
                const std::uint32_t cur = w->brickEntry(bx, by, bz);
                if (!wins(cur == 0 ? std::uint16_t{0} : w->brickCells(cur)[ci])) continue;
                if (!cells) cells = w->writableBrick(bx, by, bz);
                cells[ci] = k;
              }
        }
  }
  finish(*w);
  return VoxelWorld(std::move(w));
}

}  // namespace gapf::world
