// VoxelWorld's distance field: DynamicEDT3D per tile, built on the first query that needs it.
// Small grids keep one field over the whole grid at voxel resolution; kilometre grids use tiles
// of coarser cells, so the field exists only where queries go near obstacles
// (planning/README-voxel.md, "Distance field").
#include "voxel_world_impl.hpp"

#include "gapf/common/log.hpp"

#include <chrono>

namespace gapf::world {
using namespace voxel_detail;

void VoxelWorld::Impl::setupField() {
  const double grid_cells = static_cast<double>(n.x()) * n.y() * n.z();
  const bool single = grid_cells <= cfg.single_field_cells;
  f = cfg.distance_cell_voxels;
  if (f == 0) {
    f = 1;
    // Tiled worlds: the largest cell of at most 1.6 m (and at most a brick), so that a field
    // cell covers whole voxels and the memory of a tile stays small at 0.2 m voxels.
    if (!single)
      while (f < kBrick && 2.0 * f * res <= 1.6 + 1e-9) f *= 2;
  }
  R = f * res;
  const Eigen::Vector3i qlo = shift;
  const Eigen::Vector3i qhi = n + shift - Eigen::Vector3i::Ones();
  for (int a = 0; a < 3; ++a) {
    cmin[a] = qlo[a] / f;
    ncoarse[a] = qhi[a] / f - cmin[a] + 1;
  }
  // The field looks further than the horizon by a cell diagonal plus one cell, so that "no
  // obstacle within the field's range of this cell's centre" proves "nothing within the horizon
  // of any point of the cell".
  edt_range = horizon + (kSqrt3 + 1.0) * R;
  const double range_cells = edt_range / R;
  maxdist_sq = static_cast<int>(std::ceil(range_cells * range_cells)) + 1;
  if (single) {
    tile_edge = ncoarse;
    pad = 0;
  } else {
    tile_edge = Eigen::Vector3i::Constant(kTileEdge);
    pad = static_cast<int>(std::ceil(range_cells)) + 1;
  }
  for (int a = 0; a < 3; ++a) ntiles[a] = (ncoarse[a] + tile_edge[a] - 1) / tile_edge[a];
  const std::size_t count = static_cast<std::size_t>(ntiles.x()) * ntiles.y() * ntiles.z();
  tiles = std::make_unique<Tile[]>(count);
}

void VoxelWorld::Impl::buildTile(Tile& t, const Eigen::Vector3i& ti) const {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Vector3i cmax = cmin + ncoarse - Eigen::Vector3i::Ones();
  const Eigen::Vector3i inner_lo = cmin + ti.cwiseProduct(tile_edge);
  const Eigen::Vector3i inner_hi = (inner_lo + tile_edge - Eigen::Vector3i::Ones()).cwiseMin(cmax);
  const Eigen::Vector3i elo = (inner_lo - Eigen::Vector3i::Constant(pad)).cwiseMax(cmin);
  const Eigen::Vector3i ehi = (inner_hi + Eigen::Vector3i::Constant(pad)).cwiseMin(cmax);
  const Eigen::Vector3i size = ehi - elo + Eigen::Vector3i::Ones();
  // Occupied field cells within reach: every field cell that holds an occupied voxel.
  std::vector<char> mark(static_cast<std::size_t>(size.x()) * size.y() * size.z(), 0);
  std::size_t marked = 0;
  auto markCell = [&](const Eigen::Vector3i& c) {
    if ((c.array() < elo.array()).any() || (c.array() > ehi.array()).any()) return;
    const Eigen::Vector3i r = c - elo;
    char& m = mark[(static_cast<std::size_t>(r.x()) * size.y() + r.y()) * size.z() + r.z()];
    if (!m) {
      m = 1;
      ++marked;
    }
  };
  const Eigen::Vector3i qa = elo * f, qb = ehi * f + Eigen::Vector3i::Constant(f - 1);
  const Eigen::Vector3i ba = qa / kBrick, bb = qb / kBrick;
  for (int bx = ba.x(); bx <= bb.x(); ++bx)
    for (int by = ba.y(); by <= bb.y(); ++by)
      for (int bz = ba.z(); bz <= bb.z(); ++bz) {
        const std::uint32_t e = brickEntry(bx, by, bz);
        if (e == 0) continue;
        const Eigen::Vector3i q0(bx * kBrick, by * kBrick, bz * kBrick);
        if (slot_uniform[e - 1]) {
          for (int x = 0; x < kBrick; x += f)
            for (int y = 0; y < kBrick; y += f)
              for (int z = 0; z < kBrick; z += f) markCell((q0 + Eigen::Vector3i(x, y, z)) / f);
          continue;
        }
        const std::uint16_t* cells = brickCells(e);
        for (int x = 0; x < kBrick; ++x)
          for (int y = 0; y < kBrick; ++y)
            for (int z = 0; z < kBrick; ++z)
              if (cells[cellInBrick(x, y, z)] != 0) markCell((q0 + Eigen::Vector3i(x, y, z)) / f);
      }
  t.origin = elo;
  if (marked == 0) return;  // nothing within reach: every query in the tile is beyond the horizon
  auto edt = std::make_unique<DynamicEDT3D>(maxdist_sq);
  edt->initializeEmpty(size.x(), size.y(), size.z(), true);
  for (int x = 0; x < size.x(); ++x)
    for (int y = 0; y < size.y(); ++y)
      for (int z = 0; z < size.z(); ++z)
        if (mark[(static_cast<std::size_t>(x) * size.y() + y) * size.z() + z]) edt->occupyCell(x, y, z);
  edt->update(true);
  t.cells = mark.size();
  t.edt = std::move(edt);
  tiles_built.fetch_add(1, std::memory_order_relaxed);
  field_cells.fetch_add(t.cells, std::memory_order_relaxed);
  log::debug("voxel world: distance field of tile ({}, {}, {}): {} x {} x {} cells of {} m in {:.3f} s", ti.x(), ti.y(),
             ti.z(), size.x(), size.y(), size.z(), R,
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void VoxelWorld::Impl::buildAllTiles() const {
  for (int x = 0; x < ntiles.x(); ++x)
    for (int y = 0; y < ntiles.y(); ++y)
      for (int z = 0; z < ntiles.z(); ++z) {
        Tile& t = tiles[(static_cast<std::size_t>(x) * ntiles.y() + y) * ntiles.z() + z];
        const Eigen::Vector3i ti(x, y, z);
        std::call_once(t.once, [&] { buildTile(t, ti); });
      }
}

// DynamicEDT3D's getters are const array reads; std::call_once makes the first build of a tile
// safe when many threads query at once.
VoxelWorld::Impl::EdtHit VoxelWorld::Impl::edtAt(const Eigen::Vector3i& local_cell) const {
  EdtHit h;
  if (occupied == 0) return h;
  const Eigen::Vector3i c = (local_cell + shift) / f;
  const Eigen::Vector3i ti = (c - cmin).cwiseQuotient(tile_edge);
  Tile& t = tiles[(static_cast<std::size_t>(ti.x()) * ntiles.y() + ti.y()) * ntiles.z() + ti.z()];
  std::call_once(t.once, [&] { buildTile(t, ti); });
  if (!t.edt) {
    h.state = EdtState::Nothing;
    return h;
  }
  const Eigen::Vector3i r = c - t.origin;
  const INTPOINT3D o = t.edt->getClosestObstacle(r.x(), r.y(), r.z());
  if (o.x == DynamicEDT3D::invalidObstData) {
    h.state = EdtState::Nothing;  // no occupied cell within the field's range of this centre
    return h;
  }
  h.centre_distance = static_cast<double>(t.edt->getDistance(r.x(), r.y(), r.z())) * R;
  h.obstacle = t.origin + Eigen::Vector3i(o.x, o.y, o.z);
  h.state = EdtState::Candidate;
  return h;
}

}  // namespace gapf::world
