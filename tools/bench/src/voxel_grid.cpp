#include "voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <queue>

namespace gapf::bench {

std::string VoxelGrid::toMovingAiText() const {
  std::string out = "voxel " + std::to_string(size.x()) + " " + std::to_string(size.y()) + " " + std::to_string(size.z()) + "\n";
  char line[48];
  for (int z = 0; z < size.z(); ++z)
    for (int y = 0; y < size.y(); ++y)
      for (int x = 0; x < size.x(); ++x)
        if (blocked[at(x, y, z)]) {
          std::snprintf(line, sizeof line, "%d %d %d\n", x, y, z);
          out += line;
        }
  return out;
}

double astarLength(const VoxelGrid& g, const Eigen::Vector3i& s, const Eigen::Vector3i& t) {
  if (g.isBlocked(s.x(), s.y(), s.z()) || g.isBlocked(t.x(), t.y(), t.z())) return -1.0;
  const std::size_t n = static_cast<std::size_t>(g.size.prod());
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<std::uint8_t> closed(n, 0);
  auto h = [&](int x, int y, int z) {
    // Octile distance in 3D: admissible and consistent for these step costs.
    int a[3] = {std::abs(x - t.x()), std::abs(y - t.y()), std::abs(z - t.z())};
    std::sort(a, a + 3);
    return (std::sqrt(3.0) - std::sqrt(2.0)) * a[0] + (std::sqrt(2.0) - 1.0) * a[1] + 1.0 * a[2];
  };
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  cost[g.at(s.x(), s.y(), s.z())] = 0.0;
  open.push({h(s.x(), s.y(), s.z()), g.at(s.x(), s.y(), s.z())});
  const std::size_t goal = g.at(t.x(), t.y(), t.z());
  const auto sx = static_cast<std::size_t>(g.size.x()), sy = static_cast<std::size_t>(g.size.y());
  while (!open.empty()) {
    const std::size_t cur = open.top().second;
    open.pop();
    if (closed[cur]) continue;
    closed[cur] = 1;
    if (cur == goal) return cost[cur];
    const int x = static_cast<int>(cur % sx), y = static_cast<int>((cur / sx) % sy), z = static_cast<int>(cur / (sx * sy));
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (!dx && !dy && !dz) continue;
          bool ok = true;
          for (int ex = 0; ex <= std::abs(dx) && ok; ++ex)
            for (int ey = 0; ey <= std::abs(dy) && ok; ++ey)
              for (int ez = 0; ez <= std::abs(dz) && ok; ++ez)
                if ((ex || ey || ez) && g.isBlocked(x + ex * dx, y + ey * dy, z + ez * dz)) ok = false;
          if (!ok) continue;
          const std::size_t next = g.at(x + dx, y + dy, z + dz);
          const double c = cost[cur] + std::sqrt(double(dx * dx + dy * dy + dz * dz));
          if (c < cost[next]) {
            cost[next] = c;
            open.push({c + h(x + dx, y + dy, z + dz), next});
          }
        }
  }
  return -1.0;
}

}  // namespace gapf::bench
