// VoxelWorld's files: the OctoMap binary tree (.bt) and the class sidecar (.bt.classes). Both are
// read and written brick by brick: a brick all inside one obstacle is one pruned OctoMap node, so
// no dense grid is ever built (README-voxel.md, ".bt files").
#include "voxel_world_impl.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/common/log.hpp"

#include <octomap/OcTree.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace gapf::world {
namespace fs = std::filesystem;
using namespace voxel_detail;

namespace {

struct Sidecar {
  double resolution = 0.0;
  Aabb bounds;
  std::vector<Attr> palette;
  int default_entry = 0;  // palette index (0-based) of voxels not listed
  // Voxels that do not use the default: (first voxel, run length along z, palette index).
  // Version 1 lists single voxels (length 1).
  struct Run {
    Eigen::Vector3i v;
    int length = 1;
    int p = 0;
  };
  std::vector<Run> runs;
  // Version 2: whole bricks (8^3 voxels from a multiple of 8) that use one non-default entry.
  std::vector<std::pair<Eigen::Vector3i, int>> bricks;
};

Sidecar readSidecar(const fs::path& path) {
  const std::string text = gapf::readFile(path);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  const std::string src = path.string();
  auto fail = [&](const std::string& what) -> void {
    throw InputError(what, {src, line_no, ""});
  };
  auto nextLine = [&](const char* expect) -> std::istringstream {
    if (!std::getline(in, line)) {
      ++line_no;
      fail(std::string("truncated, expected ") + expect);
    }
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return std::istringstream(line);
  };
  auto expectEnd = [&](std::istringstream& s) {
    std::string extra;
    if (s >> extra) fail("unexpected '" + extra + "'");
  };
  Sidecar sc;
  int version = 0;
  {
    auto s = nextLine("'gapf-voxel-classes 2'");
    std::string magic;
    if (!(s >> magic >> version) || magic != "gapf-voxel-classes") fail("expected 'gapf-voxel-classes 2'");
    if (version != 1 && version != 2) fail("unsupported sidecar version " + std::to_string(version));
  }
  {
    auto s = nextLine("'resolution R'");
    std::string k;
    if (!(s >> k >> sc.resolution) || k != "resolution" || !(sc.resolution > 0.0)) fail("expected 'resolution R' with R > 0");
    expectEnd(s);
  }
  {
    auto s = nextLine("'bounds minx miny minz maxx maxy maxz'");
    std::string k;
    if (!(s >> k >> sc.bounds.min.x() >> sc.bounds.min.y() >> sc.bounds.min.z() >> sc.bounds.max.x() >>
          sc.bounds.max.y() >> sc.bounds.max.z()) ||
        k != "bounds")
      fail("expected 'bounds minx miny minz maxx maxy maxz'");
    expectEnd(s);
  }
  int count = 0;
  {
    auto s = nextLine("'palette N'");
    std::string k;
    if (!(s >> k >> count) || k != "palette" || count < 1 || count > 65535) fail("expected 'palette N' with 1 <= N <= 65535");
    expectEnd(s);
  }
  for (int i = 0; i < count; ++i) {
    auto s = nextLine("'<class> <confidence>'");
    std::string cls;
    Attr a;
    if (!(s >> cls >> a.confidence)) fail("expected '<class> <confidence>'");
    const auto c = parseObstacleClass(cls);
    if (!c) fail("unknown class '" + cls + "'");
    if (!(a.confidence > 0.0 && a.confidence <= 1.0)) fail("confidence must be in (0, 1]");
    a.cls = *c;
    expectEnd(s);
    sc.palette.push_back(a);
  }
  {
    auto s = nextLine("'default K'");
    std::string k;
    if (!(s >> k >> sc.default_entry) || k != "default" || sc.default_entry < 0 || sc.default_entry >= count)
      fail("expected 'default K' with K a palette index");
    expectEnd(s);
  }
  if (version == 2) {
    int nb = 0;
    {
      auto s = nextLine("'bricks B'");
      std::string k;
      if (!(s >> k >> nb) || k != "bricks" || nb < 0) fail("expected 'bricks B'");
      expectEnd(s);
    }
    sc.bricks.reserve(static_cast<std::size_t>(nb));
    for (int i = 0; i < nb; ++i) {
      auto s = nextLine("'i j k palette_index'");
      Eigen::Vector3i v;
      int p = 0;
      if (!(s >> v.x() >> v.y() >> v.z() >> p)) fail("expected 'i j k palette_index'");
      if ((v.array() + kKeyOffset).unaryExpr([](int c) { return c % kBrick; }).any())
        fail("a brick starts at a multiple of 8");
      if (p < 0 || p >= count) fail("palette index " + std::to_string(p) + " out of range");
      expectEnd(s);
      sc.bricks.emplace_back(v, p);
    }
  }
  const char* const what = version == 1 ? "voxels" : "runs";
  int nvox = 0;
  {
    auto s = nextLine(version == 1 ? "'voxels M'" : "'runs M'");
    std::string k;
    if (!(s >> k >> nvox) || k != what || nvox < 0) fail(std::string("expected '") + what + " M'");
    expectEnd(s);
  }
  sc.runs.reserve(static_cast<std::size_t>(nvox));
  for (int i = 0; i < nvox; ++i) {
    auto s = nextLine(version == 1 ? "'i j k palette_index'" : "'i j k length palette_index'");
    Sidecar::Run r;
    if (!(s >> r.v.x() >> r.v.y() >> r.v.z())) fail("expected 'i j k ...'");
    if (version == 2 && !(s >> r.length && r.length >= 1 && r.length <= 65536)) fail("expected a run length in [1, 65536]");
    if (!(s >> r.p)) fail("expected a palette index");
    if (r.p < 0 || r.p >= count) fail("palette index " + std::to_string(r.p) + " out of range");
    expectEnd(s);
    sc.runs.push_back(r);
  }
  return sc;
}
octomap::OcTreeKey keyOf(const Eigen::Vector3i& global) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(global.x() + kKeyOffset),
                            static_cast<octomap::key_type>(global.y() + kKeyOffset),
                            static_cast<octomap::key_type>(global.z() + kKeyOffset));
}

// Makes the node `levels` above the leaves (a cube of 2^levels voxels per edge) at `base` an
// occupied leaf. Called only for cubes no earlier insertion went into, once the root exists;
// OctoMap's public child API, so the tree stays a plain OcTree (updateInnerOccupancy and prune
// follow).
void fillCubeNode(octomap::OcTree& tree, const octomap::OcTreeKey& base, int levels, float log_odds) {
  octomap::OcTreeNode* node = tree.getRoot();
  const int depth = static_cast<int>(tree.getTreeDepth());
  for (int d = 0; d < depth - levels; ++d) {
    const unsigned pos = octomap::computeChildIdx(base, depth - 1 - d);
    node = tree.nodeChildExists(node, pos) ? tree.getNodeChild(node, pos) : tree.createNodeChild(node, pos);
  }
  node->setLogOdds(log_odds);
}

// Inserts the occupied voxels of a cube of a brick (edge `size`, from brick cell (x0, y0, z0)):
// a fully occupied cube as one node, otherwise its octants.
void insertCube(octomap::OcTree& tree, const std::uint16_t* cells, const Eigen::Vector3i& g0, int x0, int y0, int z0,
                int size, float log_odds) {
  bool full = true, empty = true;
  for (int x = x0; x < x0 + size; ++x)
    for (int y = y0; y < y0 + size; ++y)
      for (int z = z0; z < z0 + size; ++z) {
        const bool occ = cells[cellInBrick(x, y, z)] != 0;
        full = full && occ;
        empty = empty && !occ;
      }
  if (empty) return;
  if (full) {
    const int levels = size == 8 ? 3 : (size == 4 ? 2 : (size == 2 ? 1 : 0));
    fillCubeNode(tree, keyOf(g0 + Eigen::Vector3i(x0, y0, z0)), levels, log_odds);
    return;
  }
  const int h = size / 2;
  for (int i = 0; i < 8; ++i)
    insertCube(tree, cells, g0, x0 + (i & 1) * h, y0 + ((i >> 1) & 1) * h, z0 + ((i >> 2) & 1) * h, h, log_odds);
}

// Post-order pruning: OcTree::prune() stops at the first level where nothing collapses, which
// misses parents of cubes inserted already collapsed (fillCubeNode).
void pruneAll(octomap::OcTree& tree, octomap::OcTreeNode* node) {
  if (!tree.nodeHasChildren(node)) return;
  for (unsigned i = 0; i < 8; ++i)
    if (tree.nodeChildExists(node, i)) pruneAll(tree, tree.getNodeChild(node, i));
  if (node != tree.getRoot()) tree.pruneNode(node);
}

}  // namespace

VoxelWorld VoxelWorld::fromBt(const fs::path& bt, const VoxelWorldConfig& config) {
  config.validate();
  std::error_code ec;
  if (!fs::exists(bt, ec)) throw InputError("OctoMap file does not exist", {bt.string(), 0, ""});
  octomap::OcTree tree(config.resolution);
  if (!tree.readBinary(bt.string()))
    throw InputError("cannot be read as an OctoMap binary tree (.bt)", {bt.string(), 0, ""});
  VoxelWorldConfig cfg = config;
  cfg.resolution = tree.getResolution();

  const fs::path side = sidecarPath(bt);
  std::optional<Sidecar> sc;
  if (fs::exists(side, ec)) {
    sc = readSidecar(side);
    if (std::abs(sc->resolution - cfg.resolution) > 1e-9 * cfg.resolution)
      throw InputError("resolution " + fmt::format("{}", sc->resolution) + " does not match the tree's " +
                           fmt::format("{}", cfg.resolution), {side.string(), 0, ""});
  }
  Aabb bounds;
  if (sc) {
    bounds = sc->bounds;
  } else {
    if (tree.size() == 0)
      throw InputError("holds an empty tree and has no sidecar: its bounds are unknown", {bt.string(), 0, ""});
    tree.getMetricMin(bounds.min.x(), bounds.min.y(), bounds.min.z());
    tree.getMetricMax(bounds.max.x(), bounds.max.y(), bounds.max.z());
  }
  auto w = makeGrid(cfg, bounds);
  std::map<std::pair<int, double>, std::uint16_t> lookup;
  std::vector<std::uint16_t> entry;  // sidecar palette index -> ours
  std::uint16_t fill = 0;
  if (sc) {
    for (const Attr& a : sc->palette) entry.push_back(w->paletteIndex(a, lookup));
    fill = entry[static_cast<std::size_t>(sc->default_entry)];
  } else {
    fill = w->paletteIndex({cfg.default_class, cfg.default_confidence, 0.0}, lookup);
  }
  auto outside = [&](const Eigen::Vector3i& v) {
    return InputError(fmt::format("occupied voxel ({}, {}, {}) lies outside the bounds", v.x(), v.y(), v.z()),
                      {bt.string(), 0, ""});
  };
  const int depth = static_cast<int>(tree.getTreeDepth());
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int size = 1 << (depth - static_cast<int>(it.getDepth()));
    const octomap::OcTreeKey key = it.getIndexKey();
    const Eigen::Vector3i g0(key[0] - kKeyOffset, key[1] - kKeyOffset, key[2] - kKeyOffset);
    const Eigen::Vector3i l0 = g0 - w->lo;
    if (size >= kBrick) {
      // Whole bricks: one shared brick each, no voxel loop.
      for (int dx = 0; dx < size; dx += kBrick)
        for (int dy = 0; dy < size; dy += kBrick)
          for (int dz = 0; dz < size; dz += kBrick) {
            const Eigen::Vector3i q = l0 + Eigen::Vector3i(dx, dy, dz) + w->shift;
            const int bx = q.x() / kBrick, by = q.y() / kBrick, bz = q.z() / kBrick;
            if ((q.array() < 0).any() || !w->brickInGrid(bx, by, bz)) throw outside(g0 + Eigen::Vector3i(dx, dy, dz));
            w->setBrickUniform(bx, by, bz, fill);
          }
      continue;
    }
    for (int dx = 0; dx < size; ++dx)
      for (int dy = 0; dy < size; ++dy)
        for (int dz = 0; dz < size; ++dz) {
          const Eigen::Vector3i l = l0 + Eigen::Vector3i(dx, dy, dz);
          if (!w->inGrid(l)) throw outside(g0 + Eigen::Vector3i(dx, dy, dz));
          w->setCell(l, fill);
        }
  }
  if (sc) {
    for (const auto& [v, p] : sc->bricks) {
      const Eigen::Vector3i q = v - w->lo + w->shift;
      const int bx = q.x() / kBrick, by = q.y() / kBrick, bz = q.z() / kBrick;
      bool full = (q.array() >= 0).all() && w->brickInGrid(bx, by, bz);
      if (full) {
        const std::uint32_t e = w->brickEntry(bx, by, bz);
        full = e != 0;
        if (full && !w->slot_uniform[e - 1]) {
          const std::uint16_t* cells = w->brickCells(e);
          for (int i = 0; i < kBrickCells; ++i) full = full && cells[i] != 0;
        }
      }
      if (!full)
        throw InputError(fmt::format("brick at ({}, {}, {}) is not fully occupied in {} (stale sidecar?)", v.x(), v.y(),
                                     v.z(), bt.string()),
                         {side.string(), 0, ""});
      w->setBrickUniform(bx, by, bz, entry[static_cast<std::size_t>(p)]);
    }
    for (const Sidecar::Run& r : sc->runs)
      for (int i = 0; i < r.length; ++i) {
        const Eigen::Vector3i v = r.v + Eigen::Vector3i(0, 0, i);
        const Eigen::Vector3i l = v - w->lo;
        if (w->cellAt(l) == 0)
          throw InputError(fmt::format("voxel ({}, {}, {}) is not occupied in {} (stale sidecar?)", v.x(), v.y(), v.z(),
                                       bt.string()),
                           {side.string(), 0, ""});
        w->setCell(l, entry[static_cast<std::size_t>(r.p)]);
      }
  }
  finish(*w);
  return VoxelWorld(std::move(w));
}

fs::path VoxelWorld::sidecarPath(const fs::path& bt) { return fs::path(bt.string() + ".classes"); }

void VoxelWorld::saveBt(const fs::path& bt) const {
  const Impl& w = *impl_;
  const Eigen::Vector3i o = w.lo - w.shift;  // global index of storage cell 0 (a multiple of 8)
  // The tree, brick by brick: a shared (uniform) brick is one node, a mixed one its voxels.
  octomap::OcTree tree(w.res);
  const float occupied = tree.getClampingThresMaxLog();
  w.forEachBrick([&](int bx, int by, int bz, std::uint32_t e) {
    const Eigen::Vector3i g0 = o + Eigen::Vector3i(bx, by, bz) * kBrick;
    const std::uint16_t* cells = w.brickCells(e);
    if (tree.getRoot() != nullptr) {
      insertCube(tree, cells, g0, 0, 0, 0, kBrick, occupied);
      return;
    }
    // The first brick, voxel by voxel: that creates the root.
    for (int x = 0; x < kBrick; ++x)
      for (int y = 0; y < kBrick; ++y)
        for (int z = 0; z < kBrick; ++z)
          if (cells[cellInBrick(x, y, z)] != 0)
            tree.setNodeValue(keyOf(g0 + Eigen::Vector3i(x, y, z)), occupied, true);  // lazy: inner nodes below
  });
  tree.updateInnerOccupancy();
  if (tree.getRoot() != nullptr) pruneAll(tree, tree.getRoot());
  writeFileAtomicallyVia(bt, [&](const fs::path& tmp) {
    // writeBinaryConst: the tree holds only occupied, pruned leaves, already at max likelihood.
    if (!tree.writeBinaryConst(tmp.string())) throw std::runtime_error("OctoMap could not write " + bt.string());
  });
  // Sidecar: the most common palette entry is the default; other voxels are listed as runs along z.
  std::vector<std::size_t> uses(w.palette.size() + 1, 0);
  w.forEachBrick([&](int, int, int, std::uint32_t e) {
    const std::uint16_t* cells = w.brickCells(e);
    if (w.slot_uniform[e - 1]) {
      uses[cells[0]] += kBrickCells;
      return;
    }
    for (int i = 0; i < kBrickCells; ++i) ++uses[cells[i]];
  });
  std::size_t def = 1;
  for (std::size_t k = 1; k < uses.size(); ++k)
    if (uses[k] > uses[def]) def = k;
  // Whole non-default bricks as brick lines; other non-default voxels as runs along z (across
  // bricks), so a wall or a pole is a few lines.
  std::string runs, bricks;
  std::size_t run_count = 0, brick_count = 0;
  const Eigen::Vector3i nb = (w.n + w.shift + Eigen::Vector3i::Constant(kBrick - 1)) / kBrick;
  std::vector<std::uint32_t> column(static_cast<std::size_t>(nb.z()));
  for (int bx = 0; bx < nb.x(); ++bx)
    for (int by = 0; by < nb.y(); ++by) {
      bool any = false;
      for (int bz = 0; bz < nb.z(); ++bz) {
        column[static_cast<std::size_t>(bz)] = w.brickEntry(bx, by, bz);
        any = any || column[static_cast<std::size_t>(bz)] != 0;
      }
      if (!any) continue;
      for (int bz = 0; bz < nb.z(); ++bz) {
        const std::uint32_t e = column[static_cast<std::size_t>(bz)];
        if (e != 0 && w.slot_uniform[e - 1] && w.brickCells(e)[0] != def) {
          const Eigen::Vector3i g0 = o + Eigen::Vector3i(bx, by, bz) * kBrick;
          bricks += fmt::format("{} {} {} {}\n", g0.x(), g0.y(), g0.z(), w.brickCells(e)[0] - 1);
          ++brick_count;
        }
      }
      for (int x = 0; x < kBrick; ++x)
        for (int y = 0; y < kBrick; ++y) {
          std::uint16_t run_c = 0;
          int run_start = 0, run_len = 0;
          auto flush = [&] {
            if (run_len > 0 && run_c != 0 && run_c != def) {
              runs += fmt::format("{} {} {} {} {}\n", o.x() + bx * kBrick + x, o.y() + by * kBrick + y, o.z() + run_start,
                                  run_len, run_c - 1);
              ++run_count;
            }
            run_len = 0;
          };
          for (int bz = 0; bz < nb.z(); ++bz) {
            const std::uint32_t e = column[static_cast<std::size_t>(bz)];
            // Free voxels and whole bricks (listed above) break runs.
            if (e == 0 || w.slot_uniform[e - 1]) {
              flush();
              continue;
            }
            const std::uint16_t* cells = w.brickCells(e);
            for (int z = 0; z < kBrick; ++z) {
              const std::uint16_t c = cells[cellInBrick(x, y, z)];
              const int qz = bz * kBrick + z;
              if (run_len > 0 && c == run_c) {
                ++run_len;
                continue;
              }
              flush();
              run_c = c;
              run_start = qz;
              run_len = 1;
            }
          }
          flush();
        }
    }
  writeFileAtomically(sidecarPath(bt), [&](std::ostream& out) {
    out << "gapf-voxel-classes 2\n";
    out << fmt::format("resolution {}\n", w.res);
    out << fmt::format("bounds {} {} {} {} {} {}\n", w.box.min.x(), w.box.min.y(), w.box.min.z(), w.box.max.x(),
                       w.box.max.y(), w.box.max.z());
    out << "palette " << std::max<std::size_t>(w.palette.size(), 1) << "\n";
    if (w.palette.empty()) out << toString(w.cfg.default_class) << " " << fmt::format("{}", w.cfg.default_confidence) << "\n";
    for (const Attr& a : w.palette) out << toString(a.cls) << " " << fmt::format("{}", a.confidence) << "\n";
    out << "default " << (w.palette.empty() ? 0 : def - 1) << "\n";
    out << "bricks " << brick_count << "\n";
    out << bricks;
    out << "runs " << run_count << "\n";
    out << runs;
  });
}

}  // namespace gapf::world
