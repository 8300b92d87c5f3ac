#pragma once
// The ground of a DEM as planning obstacles (README "Terrain"): the planners keep the safety
// radius from what the world holds, and the volume's floor alone is a plane at the DEM's lowest
// point, so a path between detected obstacles could dip into a slope or cross a hill. These boxes
// stand on the floor and reach the highest ground of their cell.
#include "gapf/common/frames.hpp"
#include "gapf/common/obstacle.hpp"
#include "gapf/mapping/terrain.hpp"

#include <cstddef>
#include <vector>

namespace gapf::mapping {

struct TerrainObstacleConfig {
  double cell_m = 2.0;            // box footprint; widened to keep within max_cells
  std::size_t max_cells = 40000;  // bounds the planning world's size over a large volume
  double sample_m = 0.5;          // ground samples per cell, edges included (its highest is the top)
};

// Boxes (class building, confidence 1: rho0's threat distance, the least of the classes) over the
// horizontal extent of `bounds`, from bounds.min.z() up to the highest ground sampled in each
// cell; none where the ground there is at or below the floor or has no data. Ids "ground-N".
std::vector<Obstacle> terrainObstacles(const Terrain& terrain, const Aabb& bounds, const TerrainObstacleConfig& cfg = {});

}  // namespace gapf::mapping
