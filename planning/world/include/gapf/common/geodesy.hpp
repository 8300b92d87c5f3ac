#pragma once
// Geodetic positions (WGS84) and the home point: plain types that missions, telemetry, exports
// and the map's origin share. The conversion to and from the local ENU frame W needs
// GeographicLib and lives in mapping (gapf/mapping/geo.hpp, GeoFrame).
#include <optional>

namespace gapf {

// Telemetry gives altitude either relative to home/take-off or absolute (above the ellipsoid or
// sea level, as the source says); gapf/mapping/geo.hpp explains the conversion of each.
enum class AltitudeRef { RelativeToHome, Absolute };

struct Geodetic {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;
  AltitudeRef alt_ref = AltitudeRef::RelativeToHome;
};

// A home point given by the user: lat, lon and, optionally, the absolute altitude of the ground.
struct HomePoint {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  std::optional<double> ground_abs_alt_m;
};

}  // namespace gapf
