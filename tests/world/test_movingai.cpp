// Moving AI 3D benchmark parsing (SPEC "Formats"): the hand-made files in tests/data/movingai, and
// every error case with a message that names the file and line.
#include "gapf/common/input_error.hpp"
#include "gapf/world/movingai.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <queue>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace gw = gapf::world;
namespace fs = std::filesystem;

namespace {

const fs::path kData = fs::path(GAPF_TEST_DATA_DIR) / "movingai";

// Expects `f` to throw E with a message containing every one of `parts`.
template <typename E, typename F>
void expectThrowWith(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one containing '" << parts.front() << "'";
  } catch (const E& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "message: " << msg << "\nmissing: " << p;
  }
}

// 26-connected grid distance with costs 1, sqrt 2, sqrt 3, no corner cutting (every voxel of a
// move's bounding box free), out of bounds blocked: the definition of Moving AI's optimal length.
double gridDistance(const gw::MovingAiMap& map, const Eigen::Vector3i& s, const Eigen::Vector3i& g) {
  const Eigen::Vector3i n = map.size;
  std::vector<char> blocked(static_cast<size_t>(n.prod()), 0);
  auto lin = [&](const Eigen::Vector3i& v) { return static_cast<size_t>((v.x() * n.y() + v.y()) * n.z() + v.z()); };
  auto inside = [&](const Eigen::Vector3i& v) { return (v.array() >= 0).all() && (v.array() < n.array()).all(); };
  for (const auto& v : map.blocked) blocked[lin(v)] = 1;
  auto isFree = [&](const Eigen::Vector3i& v) { return inside(v) && !blocked[lin(v)]; };
  std::vector<double> dist(blocked.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::array<int, 3>>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[lin(s)] = 0.0;
  open.push({0.0, {s.x(), s.y(), s.z()}});
  while (!open.empty()) {
    const auto [d, a] = open.top();
    open.pop();
    const Eigen::Vector3i u(a[0], a[1], a[2]);
    if (u == g) return d;
    if (d > dist[lin(u)]) continue;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Eigen::Vector3i v = u + Eigen::Vector3i(dx, dy, dz);
          bool ok = true;
          for (int bx = std::min(u.x(), v.x()); ok && bx <= std::max(u.x(), v.x()); ++bx)
            for (int by = std::min(u.y(), v.y()); ok && by <= std::max(u.y(), v.y()); ++by)
              for (int bz = std::min(u.z(), v.z()); ok && bz <= std::max(u.z(), v.z()); ++bz)
                ok = isFree(Eigen::Vector3i(bx, by, bz));
          if (!ok) continue;
          const double nd = d + std::sqrt(static_cast<double>(std::abs(dx) + std::abs(dy) + std::abs(dz)));
          if (nd < dist[lin(v)]) {
            dist[lin(v)] = nd;
            open.push({nd, {v.x(), v.y(), v.z()}});
          }
        }
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

TEST(MovingAi, LoadsHandMadeMap) {
  const gw::MovingAiMap map = gw::loadMovingAiMap(kData / "small.3dmap");
  EXPECT_EQ(map.size, Eigen::Vector3i(8, 6, 5));
  ASSERT_EQ(map.blocked.size(), 26u);  // 25 distinct voxels, one listed twice
  EXPECT_EQ(map.blocked.front(), Eigen::Vector3i(3, 0, 0));
  EXPECT_EQ(map.blocked.back(), Eigen::Vector3i(1, 4, 3));
  std::set<std::tuple<int, int, int>> unique;
  for (const auto& v : map.blocked) unique.insert({v.x(), v.y(), v.z()});
  EXPECT_EQ(unique.size(), 25u);
  EXPECT_EQ(unique.count({3, 4, 1}), 0u);  // the hole in the wall
}

TEST(MovingAi, LoadsScenarioFields) {
  const fs::path scen_path = kData / "small.3dscen";
  const gw::MovingAiScenarioFile scen = gw::loadMovingAiScenario(scen_path);
  EXPECT_EQ(scen.version, 1);
  EXPECT_EQ(scen.map_file, "small.3dmap");
  ASSERT_EQ(scen.problems.size(), 5u);
  const gw::MovingAiProblem& p = scen.problems[0];
  EXPECT_EQ(p.map_name, "small.3dmap");
  EXPECT_EQ(p.start, Eigen::Vector3i(0, 2, 0));
  EXPECT_EQ(p.goal, Eigen::Vector3i(7, 2, 0));
  EXPECT_DOUBLE_EQ(p.optimal_length, 9.292529);
  EXPECT_DOUBLE_EQ(p.ratio, 1.327504);
  EXPECT_EQ(scen.problems[3].start, scen.problems[3].goal);
  EXPECT_DOUBLE_EQ(scen.problems[3].optimal_length, 0.0);
  EXPECT_EQ(gw::movingAiMapPath(scen_path, scen), kData / "small.3dmap");
  EXPECT_TRUE(fs::exists(gw::movingAiMapPath(scen_path, scen)));
}

// The hand-made scenario's optimal lengths follow the benchmark's definition (SPEC "Formats").
TEST(MovingAi, ScenarioOptimalLengthsAreGridOptimal) {
  const fs::path scen_path = kData / "small.3dscen";
  const auto scen = gw::loadMovingAiScenario(scen_path);
  const auto map = gw::loadMovingAiMap(gw::movingAiMapPath(scen_path, scen));
  for (const auto& p : scen.problems) {
    const double d = gridDistance(map, p.start, p.goal);
    EXPECT_NEAR(d, p.optimal_length, 1e-5);
    const double straight = (p.goal - p.start).cast<double>().norm();
    if (straight > 0) {
      EXPECT_NEAR(p.ratio, p.optimal_length / straight, 1e-5);
    }
  }
}

TEST(MovingAi, ToleratesCrlfAndBlankLines) {
  const auto map = gw::parseMovingAiMap("voxel 2 2 2\r\n0 0 0\r\n\r\n1 1 1\r\n", "crlf.3dmap");
  EXPECT_EQ(map.blocked.size(), 2u);
  const auto scen = gw::parseMovingAiScenario("version 1\r\nm.3dmap\r\n0 0 0 1 1 1 1.732 1\r\n\r\n", "crlf.3dscen");
  ASSERT_EQ(scen.problems.size(), 1u);
  EXPECT_EQ(scen.map_file, "m.3dmap");
  EXPECT_DOUBLE_EQ(scen.problems[0].optimal_length, 1.732);
}

TEST(MovingAi, MapErrorsNameTheLine) {
  struct Case {
    const char* text;
    std::vector<std::string> parts;
  };
  const std::vector<Case> cases = {
      {"", {"bad.3dmap:1:", "empty"}},
      {"voxl 3 3 3\n", {"bad.3dmap:1:", "voxel X Y Z"}},
      {"voxel 3 3\n", {"bad.3dmap:1:", "three sizes"}},
      {"voxel 3 x 3\n", {"bad.3dmap:1:", "'x' is not an integer"}},
      {"voxel 3 0 3\n", {"bad.3dmap:1:", "size Y"}},
      {"voxel 3 3 99999999999\n", {"bad.3dmap:1:", "out of range"}},
      {"voxel 3 3 3\n1 1\n", {"bad.3dmap:2:", "truncated"}},
      {"voxel 3 3 3\n1 1 1\n1 1.5 1\n", {"bad.3dmap:3:", "'1.5' is not an integer"}},
      {"voxel 3 3 3\n0 0 0\n\n3 0 0\n", {"bad.3dmap:4:", "outside the declared size 3 x 3 x 3"}},
      {"voxel 3 3 3\n-1 0 0\n", {"bad.3dmap:2:", "outside"}},
      {"voxel 3 3 3\n1 1 1 1\n", {"bad.3dmap:2:", "got 4 values"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    expectThrowWith<gapf::InputError>([&] { gw::parseMovingAiMap(c.text, "bad.3dmap"); }, c.parts);
  }
}

TEST(MovingAi, ScenarioErrorsNameTheLine) {
  struct Case {
    const char* text;
    std::vector<std::string> parts;
  };
  const std::vector<Case> cases = {
      {"", {"bad.3dscen:1:", "version 1"}},
      {"versio 1\nm.3dmap\n", {"bad.3dscen:1:", "expected 'version 1'"}},
      {"version 2\nm.3dmap\n", {"bad.3dscen:1:", "unsupported version 2"}},
      {"version one\nm.3dmap\n", {"bad.3dscen:1:", "not an integer"}},
      {"version 1\n", {"bad.3dscen:2:", "map file name"}},
      {"version 1\n\n", {"bad.3dscen:2:", "map file name"}},
      {"version 1\na b\n", {"bad.3dscen:2:", "map file name"}},
      {"version 1\nm.3dmap\n0 0 0 1 1 1 1.7\n", {"bad.3dscen:3:", "truncated", "got 7"}},
      {"version 1\nm.3dmap\n0 0 0 1 1 1 1.7 1 9\n", {"bad.3dscen:3:", "got 9"}},
      {"version 1\nm.3dmap\n0 0 0 1 1 1 1.7 1\n0 0 z 1 1 1 1.7 1\n", {"bad.3dscen:4:", "sz", "'z' is not an integer"}},
      {"version 1\nm.3dmap\n0 0 0 1 1 1 long 1\n", {"bad.3dscen:3:", "optimal_length"}},
      {"version 1\nm.3dmap\n0 0 0 1 1 1 1.7 nan\n", {"bad.3dscen:3:", "ratio"}},
      {"version 1\nm.3dmap\n0 0 0 1 1 1 -1 1\n", {"bad.3dscen:3:", "negative"}},
      {"version 1\nm.3dmap\n0 -1 0 1 1 1 1 1\n", {"bad.3dscen:3:", "negative"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    expectThrowWith<gapf::InputError>([&] { gw::parseMovingAiScenario(c.text, "bad.3dscen"); }, c.parts);
  }
}

TEST(MovingAi, FileErrorsNameTheFile) {
  const fs::path dir = fs::path(::testing::TempDir()) / "gapf_movingai_errors";
  fs::create_directories(dir);
  const fs::path bad = dir / "broken.3dmap";
  {
    std::ofstream(bad) << "voxel 2 2 2\n0 0\n";
  }
  expectThrowWith<gapf::InputError>([&] { gw::loadMovingAiMap(bad); }, {bad.string() + ":2:", "truncated"});
  // The parts of the error, not only its text: file and line.
  try {
    gw::loadMovingAiMap(bad);
  } catch (const gapf::InputError& e) {
    EXPECT_EQ(e.file(), bad.string());
    EXPECT_EQ(e.line(), 2);
  }
  const fs::path missing = dir / "nope.3dmap";
  expectThrowWith<gapf::InputError>([&] { gw::loadMovingAiMap(missing); }, {missing.string(), "does not exist"});
  expectThrowWith<gapf::InputError>([&] { gw::loadMovingAiScenario(dir / "nope.3dscen"); },
                                      {(dir / "nope.3dscen").string(), "does not exist"});
  fs::remove_all(dir);
}

TEST(MovingAi, VoxelCentreAndIndexAreInverse) {
  for (const double res : {1.0, 0.25, 0.3}) {
    for (const Eigen::Vector3i& i : {Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(7, 3, 11), Eigen::Vector3i(-2, 5, -9)}) {
      const gapf::Vec3 c = gw::voxelCentre(i, res);
      EXPECT_NEAR(c.x(), (i.x() + 0.5) * res, 1e-12);
      EXPECT_EQ(gw::voxelIndexOf(c, res), i);
    }
  }
}
