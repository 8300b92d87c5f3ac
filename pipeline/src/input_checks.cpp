// Step checkSequenceInputs (run_steps.hpp): everything about a sequence that can be found wrong
// from its telemetry and endpoints alone is found before its first frame is decoded.
#include "gapf/common/input_error.hpp"
#include "gapf/common/quote.hpp"
#include "gapf/pipeline/run_steps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace gapf::pipeline {
namespace {

// OctoMap keys are 16 bits: 32768 voxels on each side of the origin (voxel_world_grid.cpp).
constexpr double kOctomapHalfKeys = 32768.0;

std::string metres(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, std::abs(v) < 1e7 ? "%.1f" : "%.3g", v);
  return buf;
}

std::string poseName(const mapping::FramePose& p) {
  if (!p.frame.empty()) return "frame " + quoteUserBytes(p.frame, 80);
  if (p.source_line > 0) return "line " + std::to_string(p.source_line);
  return "block " + std::to_string(p.index);
}

}  // namespace

void checkSequenceInputs(const SequenceInput& in, const RunConfig& cfg, const SequencePoses& poses) {
  const std::string source = poses.source.empty() ? std::string("--pose") : poses.source.string();
  // The ground under a point: the DEM's (--dem) where it has data, else the flat take-off ground.
  auto groundAt = [&](const Vec3& p) {
    return poses.terrain ? poses.terrain->heightAt(p.x(), p.y()).value_or(cfg.lift.ground_z) : cfg.lift.ground_z;
  };
  const double limit = kOctomapHalfKeys * cfg.map_resolution_m - 2.0 * cfg.map_resolution_m;
  // The planning volume spans the cameras' ground positions, the obstacles (within the lifting
  // range of a camera), start and goal, grown by the bounds margin (mapping::mapBounds).
  double e0 = HUGE_VAL, e1 = -HUGE_VAL, n0 = HUGE_VAL, n1 = -HUGE_VAL;
  auto add = [&](const Vec3& p, double grow) {
    e0 = std::min(e0, p.x() - grow);
    e1 = std::max(e1, p.x() + grow);
    n0 = std::min(n0, p.y() - grow);
    n1 = std::max(n1, p.y() + grow);
  };
  for (const mapping::FramePose& p : poses.track.poses()) {
    if (!p.p_W) continue;
    if (!p.p_W->allFinite())
      throw InputError("sequence '" + in.name + "': the camera position of " + poseName(p) + " is not finite", {source, 0, ""});
    if (const double ground = groundAt(*p.p_W); p.p_W->z() < ground)
      throw InputError("sequence '" + in.name + "': the camera of " + poseName(p) + " is " + metres(ground - p.p_W->z()) +
                           " m below the ground (u = " + metres(p.p_W->z()) + " m; the ground is u = " + metres(ground) + " m)",
                       {source, p.source_line, ""});
    add(*p.p_W, cfg.lift.max_range_m + cfg.bounds_margin_m);
  }
  const std::optional<mapping::GeoFrame>& geo = poses.geo;
  for (const auto& [e, what] : {std::pair{&cfg.start, "start"}, {&cfg.goal, "goal"}}) {
    std::optional<Vec3> p = e->enu;
    if (!p && e->wgs84 && geo) p = geo->toEnu(*e->wgs84);
    if (!p) continue;  // resolved (or reported) after detection, as before
    if (const double ground = groundAt(*p); p->z() < ground)
      throw InputError(std::string(what) + " (" + metres(p->x()) + ", " + metres(p->y()) + ", " + metres(p->z()) +
                       ") is below the ground (u = " + metres(ground) + " m)");
    add(*p, cfg.bounds_margin_m);
  }
  if (!(e0 <= e1)) return;
  const double extent = std::max({std::abs(e0), std::abs(e1), std::abs(n0), std::abs(n1)});
  if (extent > limit)
    throw InputError("sequence '" + in.name + "': the flight and its endpoints span E [" + metres(e0) + ", " + metres(e1) +
                         "] m, N [" + metres(n0) + ", " + metres(n1) + "] m around the home point, beyond the map's range of +-" +
                         metres(limit) + " m (OctoMap: 32768 voxels of " + std::to_string(cfg.map_resolution_m) +
                         " m on each side); check the telemetry and --home, or use a coarser octomap.resolution_m",
                     {source, 0, ""});
}

}  // namespace gapf::pipeline
