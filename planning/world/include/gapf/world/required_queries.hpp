#pragma once
// A World that answers with another world's required queries only: each optional query (the exact
// segment queries, the near-set ones) takes the interface's default (world.hpp), whatever the
// inner world could answer. For layers that change a few answers (they override those) and for
// tests of the defaults against a world's own overrides.
#include "gapf/world/world.hpp"

#include <vector>

namespace gapf::world {

class RequiredQueriesOf : public World {
 public:
  explicit RequiredQueriesOf(const World& inner) : inner_(inner) {}

  Aabb bounds() const override { return inner_.bounds(); }
  bool isFree(const Vec3& p_W, double radius) const override { return inner_.isFree(p_W, radius); }
  bool isSegmentFree(const Vec3& a_W, const Vec3& b_W, double radius) const override {
    return inner_.isSegmentFree(a_W, b_W, radius);
  }
  double clearance(const Vec3& p_W) const override { return inner_.clearance(p_W); }
  void nearObstacles(const Vec3& p_W, double range, std::vector<NearObstacle>& out) const override {
    inner_.nearObstacles(p_W, range, out);
  }
  double maxThreatDistance() const override { return inner_.maxThreatDistance(); }

 private:
  const World& inner_;
};

}  // namespace gapf::world
