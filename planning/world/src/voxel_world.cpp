// VoxelWorld's public queries (World), over the grid of voxel_world_grid.cpp. Rasterisation is in
// voxel_world_raster.cpp, the distance field in voxel_world_distance.cpp, .bt and sidecar I/O in
// voxel_world_io.cpp (README-voxel.md).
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

// ---- construction -----------------------------------------------------------------------------

VoxelWorld::VoxelWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VoxelWorld::VoxelWorld(VoxelWorld&&) noexcept = default;
VoxelWorld& VoxelWorld::operator=(VoxelWorld&&) noexcept = default;
VoxelWorld::~VoxelWorld() = default;

// ---- queries ----------------------------------------------------------------------------------

Aabb VoxelWorld::bounds() const { return impl_->box; }

bool VoxelWorld::isFree(const Vec3& p_W, double radius) const {
  const Impl& w = *impl_;
  if (!w.box.contains(p_W)) return false;
  if (std::isnan(radius)) return false;
  if (w.occupied == 0) return true;
  if (radius < 0.0) return clearance(p_W) > radius;
  const Eigen::Vector3i c = w.localIndex(p_W);  // inside the grid: the grid covers the bounds
  const Impl::EdtHit h = w.edtAt(c);
  if (w.edtLowerBound(h) > radius) return true;
  if (h.state == Impl::EdtState::Candidate && w.f == 1 &&
      w.cubeDistance2(p_W, h.obstacle - w.shift) <= radius * radius)
    return false;
  return !w.anyOccupiedWithin(p_W, radius);
}

bool VoxelWorld::isSegmentFree(const Vec3& a_W, const Vec3& b_W, double radius) const {
  const Impl& w = *impl_;
  // The bounds are convex: both ends inside means the whole segment is.
  if (!w.box.contains(a_W) || !w.box.contains(b_W) || std::isnan(radius)) return false;
  if (w.occupied == 0) return true;
  const double length = (b_W - a_W).norm();
  if (!(length > 0.0)) return isFree(a_W, radius);
  if (radius < 0.0) radius = 0.0;  // a negative radius cannot make a segment "more" free
  const Vec3 dir = (b_W - a_W) / length;
  // Sphere tracing on the exact distance D (1-Lipschitz): every point closer than D(x) - radius
  // to x is free, so the walk skips that far. Far from obstacles the EDT's O(1) lower bound gives
  // the step; near them an exact local search does. A step below `margin` ends the walk
  // (conservative: some point of the segment is within radius + margin of a voxel).
  const double margin = w.res / 8.0;
  // Near voxels the exact local search gives the step, up to one field cell (a voxel when the
  // field is at voxel resolution, as before tiling).
  const double local_window = radius + w.R;
  double t = 0.0;
  for (;;) {
    const Vec3 x = a_W + t * dir;
    const double lb = w.edtLowerBound(w.edtAt(w.localIndex(x)));
    double step = lb - radius;
    if (step < w.R) {
      const double d = w.localDistance(x, local_window);
      if (d <= radius) return false;
      step = std::max(step, d - radius);
      if (step < margin) return false;
    }
    if (t + step > length) return true;
    t += step;
  }
}

double VoxelWorld::clearance(const Vec3& p_W) const {
  const auto o = impl_->nearest(p_W, impl_->horizon);
  return o ? o->distance : kInf;
}

void VoxelWorld::nearObstacles(const Vec3& p_W, double range, std::vector<NearObstacle>& out) const {
  out.clear();
  if (!(range >= 0.0)) return;
  if (auto o = impl_->nearest(p_W, range)) out.push_back(*o);
}

std::optional<NearObstacle> VoxelWorld::nearestObstacle(const Vec3& p_W, double range) const {
  return impl_->nearest(p_W, range);
}

double VoxelWorld::maxThreatDistance() const { return impl_->max_rho; }
std::size_t VoxelWorld::occupiedVoxelCount() const { return impl_->occupied; }
double VoxelWorld::resolution() const { return impl_->res; }
double VoxelWorld::horizon() const { return impl_->horizon; }
const VoxelWorldConfig& VoxelWorld::config() const { return impl_->cfg; }
Eigen::Vector3i VoxelWorld::voxelIndex(const Vec3& p_W) const { return impl_->globalIndex(p_W); }
Vec3 VoxelWorld::voxelCentre(const Eigen::Vector3i& index) const {
  return (index.cast<double>().array() + 0.5) * impl_->res;
}
bool VoxelWorld::isOccupied(const Eigen::Vector3i& index) const { return impl_->cellAt(index - impl_->lo) != 0; }

std::optional<VoxelInfo> VoxelWorld::voxel(const Eigen::Vector3i& index) const {
  const std::uint16_t c = impl_->cellAt(index - impl_->lo);
  if (c == 0) return std::nullopt;
  const Attr& a = impl_->palette[c - 1u];
  return VoxelInfo{index, a.cls, a.confidence, a.rho};
}

std::optional<VoxelInfo> VoxelWorld::voxelAt(const Vec3& p_W) const { return voxel(voxelIndex(p_W)); }

std::vector<Eigen::Vector3i> VoxelWorld::occupiedVoxels() const {
  const Impl& w = *impl_;
  std::vector<Eigen::Vector3i> out;
  out.reserve(w.occupied);
  const Eigen::Vector3i o = w.lo - w.shift;
  w.forEachBrick([&](int bx, int by, int bz, std::uint32_t e) {
    const std::uint16_t* cells = w.brickCells(e);
    for (int x = 0; x < kBrick; ++x)
      for (int y = 0; y < kBrick; ++y)
        for (int z = 0; z < kBrick; ++z)
          if (cells[cellInBrick(x, y, z)] != 0)
            out.emplace_back(o.x() + bx * kBrick + x, o.y() + by * kBrick + y, o.z() + bz * kBrick + z);
  });
  std::sort(out.begin(), out.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  });
  return out;
}

double VoxelWorld::edtDistance(const Vec3& p_W) const {
  const Impl& w = *impl_;
  const Eigen::Vector3i c = w.localIndex(p_W);
  if (!w.inGrid(c) || w.occupied == 0) return kInf;
  const Impl::EdtHit h = w.edtAt(c);
  return h.state == Impl::EdtState::Candidate ? h.centre_distance : kInf;
}

std::size_t VoxelWorld::storedBrickCells() const { return impl_->stored_cells; }
std::size_t VoxelWorld::distanceFieldCells() const { return impl_->field_cells.load(); }
std::size_t VoxelWorld::distanceTilesBuilt() const { return impl_->tiles_built.load(); }
double VoxelWorld::distanceCellSize() const { return impl_->R; }

}  // namespace gapf::world
