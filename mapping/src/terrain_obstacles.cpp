#include "gapf/mapping/terrain_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

namespace gapf::mapping {

std::vector<Obstacle> terrainObstacles(const Terrain& terrain, const Aabb& bounds, const TerrainObstacleConfig& cfg) {
  std::vector<Obstacle> out;
  if (terrain.isFlat()) return out;
  const Vec3 size = bounds.max - bounds.min;
  if (!(size.x() > 0.0 && size.y() > 0.0)) return out;
  const double area = size.x() * size.y();
  const double cell = std::max(cfg.cell_m, std::sqrt(area / static_cast<double>(std::max<std::size_t>(cfg.max_cells, 1))));
  // Whole cells of at least `cell` that tile the extent exactly (so no more than max_cells).
  const int nx = std::max(1, static_cast<int>(std::floor(size.x() / cell))), ny = std::max(1, static_cast<int>(std::floor(size.y() / cell)));
  const double cx = size.x() / nx, cy = size.y() / ny;
  const int sx = std::max(1, static_cast<int>(std::ceil(cx / cfg.sample_m))), sy = std::max(1, static_cast<int>(std::ceil(cy / cfg.sample_m)));
  const double floor_z = bounds.min.z();
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x0 = bounds.min.x() + i * cx, y0 = bounds.min.y() + j * cy;
      std::optional<double> top;
      for (int b = 0; b <= sy; ++b)
        for (int a = 0; a <= sx; ++a)
          if (const auto z = terrain.heightAt(x0 + cx * a / sx, y0 + cy * b / sy)) top = top ? std::max(*top, *z) : *z;
      if (!top || !(*top > floor_z)) continue;
      Obstacle o;
      o.id = "ground-" + std::to_string(out.size());
      o.shape = Shape::Box;
      o.cls = ObstacleClass::Building;
      o.confidence = 1.0;
      o.p_W = Vec3(x0 + 0.5 * cx, y0 + 0.5 * cy, 0.5 * (floor_z + *top));
      o.half_extents = Vec3(0.5 * cx, 0.5 * cy, 0.5 * (*top - floor_z));
      out.push_back(std::move(o));
    }
  return out;
}

}  // namespace gapf::mapping
