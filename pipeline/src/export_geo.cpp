// W (local ENU at the home point, frames.hpp) -> WGS84 through GeographicLib::LocalCartesian.
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/export.hpp"

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>
#include <stdexcept>

namespace gapf::pipeline {

struct EnuToWgs84::Impl {
  GeographicLib::LocalCartesian local;
};

EnuToWgs84::EnuToWgs84(const GeoPoint& home) : home_(home) {
  if (!std::isfinite(home.lat) || !std::isfinite(home.lon) || !std::isfinite(home.alt) || std::abs(home.lat) > 90.0 ||
      std::abs(home.lon) > 180.0)
    throw InputError("home point: lat must be in [-90, 90], lon in [-180, 180], all finite");
  impl_ = std::make_shared<const Impl>(Impl{GeographicLib::LocalCartesian(home.lat, home.lon, home.alt)});
}

GeoWaypoint EnuToWgs84::operator()(const Vec3& p_W) const {
  GeoWaypoint g;
  double h = 0.0;
  impl_->local.Reverse(p_W.x(), p_W.y(), p_W.z(), g.lat, g.lon, h);
  // Height above the home point's ellipsoidal height: what QGC frame 3 (GLOBAL_RELATIVE_ALT)
  // means. It differs from p_W.z() by the earth's curvature (about d^2 / 2R: 0.08 mm at 1 km).
  g.alt_rel = h - home_.alt;
  return g;
}

}  // namespace gapf::pipeline
