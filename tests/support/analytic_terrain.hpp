#pragma once
// A terrain with a closed-form height, for tests. It is not flat (isFlat() is false), so the code
// under test takes its DEM path, and it uses the interface's default ray search.
#include "gapf/mapping/terrain.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <utility>

namespace gapf::testing {

class AnalyticTerrain final : public mapping::Terrain {
 public:
  // height(x, y) in W, nullopt where there is no data; [min_height, max_height] bounds it.
  using Height = std::function<std::optional<double>(double x, double y)>;
  AnalyticTerrain(Height height, double min_height, double max_height)
      : height_(std::move(height)), min_(min_height), max_(max_height) {}

  std::optional<double> heightAt(double x, double y) const override { return height_(x, y); }
  double minHeight() const override { return min_; }
  double maxHeight() const override { return max_; }
  mapping::TerrainInfo info() const override { return {}; }

 private:
  Height height_;
  double min_, max_;
};

// Ground `z` metres above the take-off height everywhere.
inline std::shared_ptr<AnalyticTerrain> raisedGround(double z) {
  return std::make_shared<AnalyticTerrain>([z](double, double) { return std::optional<double>(z); }, z, z);
}

}  // namespace gapf::testing
