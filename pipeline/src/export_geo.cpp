// W (local ENU at the home point, frames.hpp) -> WGS84 for the exporters, through mapping's one
// geodesy wrapper (mapping::GeoFrame, GeographicLib::LocalCartesian).
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/geo.hpp"
#include "gapf/pipeline/export.hpp"

#include <cmath>

namespace gapf::pipeline {

struct EnuToWgs84::Impl {
  mapping::GeoFrame frame;
};

EnuToWgs84::EnuToWgs84(const GeoPoint& home) : home_(home) {
  if (!std::isfinite(home.lat) || !std::isfinite(home.lon) || !std::isfinite(home.alt) || std::abs(home.lat) > 90.0 ||
      std::abs(home.lon) > 180.0)
    throw InputError("home point: lat must be in [-90, 90], lon in [-180, 180], all finite");
  impl_ = std::make_shared<const Impl>(Impl{mapping::GeoFrame::atEllipsoidalHeight(home.lat, home.lon, home.alt)});
}

GeoWaypoint EnuToWgs84::operator()(const Vec3& p_W) const {
  // alt: the height above the home point's ellipsoidal height, what QGC frame 3
  // (GLOBAL_RELATIVE_ALT) means.
  const mapping::Geodetic g = impl_->frame.toGeodetic(p_W);
  return {g.lat_deg, g.lon_deg, g.alt_m};
}

}  // namespace gapf::pipeline
