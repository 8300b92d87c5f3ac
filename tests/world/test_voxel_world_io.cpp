// The class sidecar of map.bt: version 2 (whole bricks and z-runs) round-trips every voxel's
// class and confidence, stays small for solid obstacles, still reads version 1 files, and
// rejects a brick line that the tree does not back.
#include "gapf/world/voxel_world.hpp"
#include "gapf/common/atomic_file.hpp"
#include "obstacle_shapes.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gw = gapf::world;
namespace fs = std::filesystem;
using gapf::ObstacleClass;
using gapf::Vec3;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Two solid buildings (one the default entry), a pole and a tree column that overlap it.
std::vector<gapf::Obstacle> world() {
  using gapf::testing::boxAt;
  using gapf::testing::columnAt;
  return {boxAt(ObstacleClass::Building, Vec3(10, 10, 6), Vec3(8, 8, 6), 0.9, "B1"),
          boxAt(ObstacleClass::Building, Vec3(30, 12, 4), Vec3(5, 6, 4), 0.7, "B2"),
          columnAt(ObstacleClass::Pole, Vec3(22, 25, 0), 0.3, 10, 0.8, "P1"),
          columnAt(ObstacleClass::Tree, Vec3(17, 10, 0), 2.5, 14, 0.6, "T1")};
}

void expectSameVoxels(const gw::VoxelWorld& a, const gw::VoxelWorld& b) {
  const auto va = a.occupiedVoxels();
  ASSERT_EQ(va, b.occupiedVoxels());
  for (const auto& v : va) {
    const auto x = a.voxel(v), y = b.voxel(v);
    ASSERT_TRUE(x && y);
    EXPECT_EQ(x->cls, y->cls) << v.transpose();
    EXPECT_DOUBLE_EQ(x->confidence, y->confidence) << v.transpose();
  }
}

// world() at 0.5 m in a 40 x 30 x 16 m box, saved as `bt` (with its sidecar).
gw::VoxelWorld savedHalfMetreWorld(const fs::path& bt) {
  gw::VoxelWorldConfig cfg;
  cfg.resolution = 0.5;
  auto w = gw::VoxelWorld::fromObstacles(world(), gapf::Aabb{Vec3(0, 0, 0), Vec3(40, 30, 16)}, cfg);
  w.saveBt(bt);
  return w;
}

}  // namespace

TEST(VoxelWorldIo, SidecarVersion2RoundTripsAndStaysSmall) {
  const fs::path dir = freshDir("gapf_voxel_io_v2");
  gw::VoxelWorldConfig cfg;
  cfg.resolution = 0.25;
  const gapf::Aabb bounds{Vec3(-1.1, -1.1, 0), Vec3(40, 30, 16)};
  const auto w = gw::VoxelWorld::fromObstacles(world(), bounds, cfg);
  w.saveBt(dir / "w.bt");
  const auto r = gw::VoxelWorld::fromBt(dir / "w.bt");
  expectSameVoxels(w, r);
  EXPECT_EQ(r.bounds().min, bounds.min);
  EXPECT_EQ(r.bounds().max, bounds.max);
  // Far fewer lines than non-default voxels: whole bricks and runs along z.
  const std::string text = gapf::readFile(gw::VoxelWorld::sidecarPath(dir / "w.bt"));
  std::size_t lines = 0;
  for (const char ch : text) lines += ch == '\n';
  std::size_t non_default = 0;
  for (const auto& v : w.occupiedVoxels())
    if (w.voxel(v)->confidence != 0.9) ++non_default;
  EXPECT_GT(non_default, 20000u);
  EXPECT_LT(lines * 20, non_default) << lines << " lines for " << non_default << " voxels";
  EXPECT_EQ(text.rfind("gapf-voxel-classes 2\n", 0), 0u);
  fs::remove_all(dir);
}

TEST(VoxelWorldIo, ReadsVersion1Sidecars) {
  const fs::path dir = freshDir("gapf_voxel_io_v1");
  const auto w = savedHalfMetreWorld(dir / "w.bt");
  // A version 1 sidecar as older versions wrote it: one line per voxel off the default.
  std::map<std::pair<int, double>, int> palette;
  std::vector<std::pair<ObstacleClass, double>> entries;
  std::ostringstream body;
  std::size_t listed = 0;
  for (const auto& v : w.occupiedVoxels()) {
    const auto info = *w.voxel(v);
    const auto key = std::make_pair(static_cast<int>(info.cls), info.confidence);
    if (!palette.count(key)) {
      palette[key] = static_cast<int>(entries.size());
      entries.emplace_back(info.cls, info.confidence);
    }
    const int p = palette[key];
    if (p == 0) continue;  // entry 0 is the default
    body << v.x() << " " << v.y() << " " << v.z() << " " << p << "\n";
    ++listed;
  }
  {
    std::ofstream out(gw::VoxelWorld::sidecarPath(dir / "w.bt"));
    out << "gapf-voxel-classes 1\nresolution 0.5\nbounds 0 0 0 40 30 16\npalette " << entries.size() << "\n";
    for (const auto& [c, conf] : entries) out << gapf::toString(c) << " " << conf << "\n";
    out << "default 0\nvoxels " << listed << "\n" << body.str();
  }
  const auto r = gw::VoxelWorld::fromBt(dir / "w.bt");
  expectSameVoxels(w, r);
  fs::remove_all(dir);
}

TEST(VoxelWorldIo, BrickLineTheTreeDoesNotBackIsAnError) {
  const fs::path dir = freshDir("gapf_voxel_io_stale");
  const auto w = savedHalfMetreWorld(dir / "w.bt");
  std::string text = gapf::readFile(gw::VoxelWorld::sidecarPath(dir / "w.bt"));
  const auto at = text.find("bricks ");
  ASSERT_NE(at, std::string::npos);
  const auto eol = text.find('\n', at);
  const int count = std::stoi(text.substr(at + 7, eol - at - 7));
  // One more brick, in the empty sky.
  text = text.substr(0, at) + "bricks " + std::to_string(count + 1) + "\n56 40 24 0\n" + text.substr(eol + 1);
  {
    std::ofstream(gw::VoxelWorld::sidecarPath(dir / "w.bt")) << text;
  }
  try {
    (void)gw::VoxelWorld::fromBt(dir / "w.bt");
    ADD_FAILURE() << "no exception";
  } catch (const gapf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not fully occupied"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
