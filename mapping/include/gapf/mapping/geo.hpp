#pragma once
// Geodetic (WGS84) <-> local ENU world frame W, through GeographicLib::LocalCartesian.
//
// W's origin is a ground point (lat0, lon0) and W's z = 0 is the ground there. Telemetry gives
// altitude either relative to home/take-off (DJI rel_alt, H, BAROMETER, pose files' "rel_alt")
// or absolute (DJI abs_alt, pose files' "alt"/"abs_alt"). Relative altitudes are heights above W's z = 0
// directly; absolute ones need the absolute altitude of that ground (`ground_abs_alt`).
// Over a few hundred metres the ellipsoid's curvature (d^2 / 2R: 8 cm at 1 km) is ignored by the
// flat-ground lifting; the conversion itself is exact.
#include "gapf/common/frames.hpp"
#include "gapf/common/geodesy.hpp"

#include <memory>
#include <optional>

namespace gapf::mapping {

// The plain geodetic types are gapf::world's (gapf/common/geodesy.hpp); the names stay mapping's too.
using gapf::AltitudeRef;
using gapf::Geodetic;
using gapf::HomePoint;

class GeoFrame {
 public:
  // Throws gapf::InputError for lat/lon out of range or non-finite values.
  GeoFrame(double lat0_deg, double lon0_deg, std::optional<double> ground_abs_alt_m = std::nullopt);
  // The exporters' frame (gapf export, mission files): W's z = 0 at the ellipsoidal height h0 of
  // the home point, so that toGeodetic's alt_m is the height above it (QGC frame 3,
  // GLOBAL_RELATIVE_ALT); absolute altitudes are taken as ellipsoidal heights. It differs from
  // the ground frame above by the earth's curvature (about d^2 / 2R: 0.08 mm at 1 km).
  static GeoFrame atEllipsoidalHeight(double lat0_deg, double lon0_deg, double h0_m);
  ~GeoFrame();
  GeoFrame(const GeoFrame&);
  GeoFrame& operator=(const GeoFrame&);

  double originLat() const { return lat0_; }
  double originLon() const { return lon0_; }
  std::optional<double> groundAbsoluteAltitude() const { return ground_abs_alt_; }

  // Throws gapf::InputError for an absolute altitude when the ground's absolute altitude is
  // unknown (give a home point with its altitude).
  Vec3 toEnu(const Geodetic& g) const;
  // Inverse: alt_m relative to W's ground (AltitudeRef::RelativeToHome).
  Geodetic toGeodetic(const Vec3& p_W) const;
  // The absolute altitude of p_W, when the ground's absolute altitude is known.
  std::optional<double> absoluteAltitude(const Vec3& p_W) const;

 private:
  struct Impl;
  double lat0_, lon0_;
  std::optional<double> ground_abs_alt_;
  double origin_h_ = 0.0;  // ellipsoidal height of W's origin (LocalCartesian's)
  std::unique_ptr<Impl> impl_;
};

void validateLatLon(double lat_deg, double lon_deg, const char* what);

}  // namespace gapf::mapping
