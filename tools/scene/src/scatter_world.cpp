#include "gapf/scene/scatter_world.hpp"

#include <random>

namespace gapf::scene {

namespace {

double uniform(std::mt19937_64& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

// A standing column (pole or sign post) at (x, y) on the ground.
void column(gapf::Obstacle& o, std::mt19937_64& rng, double x, double y, ObstacleClass cls, double r_lo,
            double r_hi, double h_lo, double h_hi) {
  o.shape = gapf::Shape::Column;
  o.cls = cls;
  o.radius = uniform(rng, r_lo, r_hi);
  o.height = uniform(rng, h_lo, h_hi);
  o.p_W = Vec3(x, y, 0.0);
}

}  // namespace

std::vector<gapf::Obstacle> scatterWorld(int count, double size, std::uint64_t seed, const std::string& id_prefix) {
  std::mt19937_64 rng(seed);
  std::vector<gapf::Obstacle> out;
  for (int i = 0; i < count; ++i) {
    gapf::Obstacle o;
    o.id = id_prefix + std::to_string(i);
    o.confidence = uniform(rng, 0.5, 0.99);
    const double x = uniform(rng, 20, size - 20), y = uniform(rng, 20, size - 20);
    switch (i % 4) {
      case 0:
        o.shape = gapf::Shape::Sphere;
        o.cls = ObstacleClass::Tree;
        o.radius = uniform(rng, 1.5, 4.0);
        o.p_W = Vec3(x, y, uniform(rng, 5.0, 14.0));
        break;
      case 1: column(o, rng, x, y, ObstacleClass::Pole, 0.15, 0.35, 6.0, 14.0); break;
      case 2: column(o, rng, x, y, ObstacleClass::Sign, 0.4, 0.8, 2.0, 4.0); break;
      default:
        o.shape = gapf::Shape::Box;
        o.cls = ObstacleClass::Building;
        // Named draws, z first: function arguments have no evaluation order, so the former
        // Vec3(uniform(..), uniform(..), uniform(..)) drew differently under GCC and clang. GCC
        // drew z, y, x, so this keeps its worlds (and the figures quoted from them).
        const double hz = uniform(rng, 3.0, 12.0);
        const double hy = uniform(rng, 3.0, 10.0);
        const double hx = uniform(rng, 3.0, 10.0);
        o.half_extents = Vec3(hx, hy, hz);
        o.p_W = Vec3(x, y, o.half_extents.z());
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace gapf::scene
