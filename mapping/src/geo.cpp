#include "gapf/common/input_error.hpp"
#include "gapf/mapping/geo.hpp"

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace gapf::mapping {

void validateLatLon(double lat, double lon, const char* what) {
  if (!std::isfinite(lat) || !std::isfinite(lon) || std::abs(lat) > 90.0 || std::abs(lon) > 180.0)
    throw InputError(std::string(what) + ": latitude/longitude out of range (" +
                                std::to_string(lat) + ", " + std::to_string(lon) + ")");
}

struct GeoFrame::Impl {
  GeographicLib::LocalCartesian lc;
};

GeoFrame::GeoFrame(double lat0, double lon0, std::optional<double> ground_abs_alt)
    : lat0_(lat0), lon0_(lon0), ground_abs_alt_(ground_abs_alt) {
  validateLatLon(lat0, lon0, "origin of W");
  if (ground_abs_alt && !std::isfinite(*ground_abs_alt))
    throw InputError("origin of W: ground altitude is not finite");
  // The origin sits at height 0: relative altitudes are heights above it.
  impl_ = std::make_unique<Impl>(Impl{GeographicLib::LocalCartesian(lat0, lon0, 0.0)});
}
GeoFrame GeoFrame::atEllipsoidalHeight(double lat0, double lon0, double h0) {
  GeoFrame f(lat0, lon0, h0);
  f.origin_h_ = h0;
  f.impl_ = std::make_unique<Impl>(Impl{GeographicLib::LocalCartesian(lat0, lon0, h0)});
  return f;
}
GeoFrame::~GeoFrame() = default;
GeoFrame::GeoFrame(const GeoFrame& o)
    : lat0_(o.lat0_), lon0_(o.lon0_), ground_abs_alt_(o.ground_abs_alt_), origin_h_(o.origin_h_),
      impl_(std::make_unique<Impl>(*o.impl_)) {}
GeoFrame& GeoFrame::operator=(const GeoFrame& o) {
  if (this != &o) {
    lat0_ = o.lat0_;
    lon0_ = o.lon0_;
    ground_abs_alt_ = o.ground_abs_alt_;
    origin_h_ = o.origin_h_;
    impl_ = std::make_unique<Impl>(*o.impl_);
  }
  return *this;
}

Vec3 GeoFrame::toEnu(const Geodetic& g) const {
  validateLatLon(g.lat_deg, g.lon_deg, "position");
  double h = g.alt_m;
  if (g.alt_ref == AltitudeRef::Absolute) {
    if (!ground_abs_alt_)
      throw InputError(
          "an absolute altitude needs the absolute altitude of the ground at the home point "
          "(give a home point with its altitude)");
    h -= *ground_abs_alt_;
  }
  double x, y, z;
  impl_->lc.Forward(g.lat_deg, g.lon_deg, origin_h_ != 0.0 ? h + origin_h_ : h, x, y, z);
  return {x, y, z};
}

Geodetic GeoFrame::toGeodetic(const Vec3& p_W) const {
  Geodetic g;
  impl_->lc.Reverse(p_W.x(), p_W.y(), p_W.z(), g.lat_deg, g.lon_deg, g.alt_m);
  g.alt_m -= origin_h_;
  g.alt_ref = AltitudeRef::RelativeToHome;
  return g;
}

std::optional<double> GeoFrame::absoluteAltitude(const Vec3& p_W) const {
  if (!ground_abs_alt_) return std::nullopt;
  return toGeodetic(p_W).alt_m + *ground_abs_alt_;
}

}  // namespace gapf::mapping
