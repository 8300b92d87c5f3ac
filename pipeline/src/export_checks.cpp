// What must not leave gapf as a mission (pipeline/README-export.md "Refused paths"): a path that
// is not a complete success, or a waypoint a vehicle could not fly to.
#include "gapf/common/input_error.hpp"
#include "gapf/common/number_text.hpp"
#include "gapf/common/quote.hpp"
#include "gapf/pipeline/export.hpp"

#include <cstdio>
#include <string>

namespace gapf::pipeline {
namespace {

// Waypoints on the volume's faces are inside; rounding of the written numbers is not an escape.
constexpr double kVolumeTolerance = 1e-6;

std::string point(const Vec3& p) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
  return buf;
}

std::string shortNumber(double v) { return significantDigits(v, 3); }

}  // namespace

void checkExportable(const PathDocument& doc, const ExportConfig& config) {
  if (doc.status != "exact" && !config.allow_partial) {
    const std::string status = doc.status.empty() ? std::string("missing") : "'" + gapf::quoteUserBytes(doc.status, 64) + "'";
    throw InputError("the path's status is " + status +
                         ", not 'exact': a mission tool would fly it as given, so it is not exported "
                         "(--allow-partial exports it marked partial)",
                     {doc.source, 0, "status"});
  }
  // Without a recorded volume the floor is the ground plane of W (z = 0).
  const double floor = doc.bounds ? doc.bounds->min.z() : 0.0;
  for (size_t i = 0; i < doc.waypoints.size(); ++i) {
    const Vec3& p = doc.waypoints[i].p_W;
    const std::string field = "waypoints[" + std::to_string(i) + "].enu";
    if (p.z() < floor - kVolumeTolerance)
      throw InputError("waypoint " + point(p) + " is below the ground (the volume's floor u = " + shortNumber(floor) + " m): refusing to export it",
                       {doc.source, 0, field});
    if (doc.bounds && !doc.bounds->inflated(kVolumeTolerance).contains(p))
      throw InputError("waypoint " + point(p) + " is outside the planning volume " + point(doc.bounds->min) + " .. " +
                           point(doc.bounds->max) + " (\"bounds\"): refusing to export it",
                       {doc.source, 0, field});
  }
}

}  // namespace gapf::pipeline
