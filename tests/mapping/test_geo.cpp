// Geodetic <-> local ENU (GeographicLib::LocalCartesian) and the choice of W's origin.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/geo.hpp"
#include "gapf/mapping/telemetry.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace gapf;
using namespace gapf::mapping;

TEST(Geo, RoundTripIsExactToMillimetres) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> off(-0.02, 0.02), alt(0, 300);
  for (auto [lat0, lon0] : {std::pair{41.4247, 2.2341}, std::pair{-20.2532, 149.0251}, std::pair{64.1, -21.9},
                            std::pair{0.0, 179.995}, std::pair{-33.9, 18.4}}) {
    const GeoFrame geo(lat0, lon0);
    for (int i = 0; i < 50; ++i) {
      Geodetic g;
      g.lat_deg = lat0 + off(rng);
      g.lon_deg = lon0 + off(rng);
      if (g.lon_deg > 180) g.lon_deg -= 360;
      g.alt_m = alt(rng);
      const Vec3 p = geo.toEnu(g);
      const Geodetic back = geo.toGeodetic(p);
      EXPECT_NEAR(back.lat_deg, g.lat_deg, 1e-9);
      EXPECT_NEAR(std::remainder(back.lon_deg - g.lon_deg, 360.0), 0.0, 1e-9);
      EXPECT_NEAR(back.alt_m, g.alt_m, 1e-6);
      EXPECT_NEAR((geo.toEnu(back) - p).norm(), 0.0, 1e-6);
    }
  }
}

TEST(Geo, AxesAreEastNorthUp) {
  const GeoFrame geo(47.0, 8.0);
  const Vec3 east = geo.toEnu({47.0, 8.001, 0.0});
  const Vec3 north = geo.toEnu({47.001, 8.0, 0.0});
  const Vec3 up = geo.toEnu({47.0, 8.0, 25.0});
  EXPECT_NEAR(east.x(), 76.0, 0.2);  // 0.001 deg of longitude at 47 N ~ 76 m
  EXPECT_NEAR(east.y(), 0.0, 0.01);
  EXPECT_NEAR(north.y(), 111.2, 0.2);
  EXPECT_NEAR(north.x(), 0.0, 1e-6);
  EXPECT_NEAR(up.z(), 25.0, 1e-9);
  EXPECT_NEAR(up.head<2>().norm(), 0.0, 1e-9);
}

TEST(Geo, AbsoluteAltitudesNeedTheGroundAltitude) {
  const GeoFrame no_ground(47.0, 8.0);
  EXPECT_THROW(no_ground.toEnu({47.0, 8.0, 500.0, AltitudeRef::Absolute}), gapf::InputError);
  EXPECT_FALSE(no_ground.absoluteAltitude(Vec3(0, 0, 10)));
  const GeoFrame geo(47.0, 8.0, 420.0);
  EXPECT_NEAR(geo.toEnu({47.0, 8.0, 450.0, AltitudeRef::Absolute}).z(), 30.0, 1e-9);
  EXPECT_NEAR(*geo.absoluteAltitude(Vec3(0, 0, 30)), 450.0, 1e-9);
  EXPECT_THROW(GeoFrame(91.0, 0.0), gapf::InputError);
  EXPECT_THROW(GeoFrame(0.0, 181.0), gapf::InputError);
}

TEST(Geo, OriginIsTheHomePointElseTheFirstFrame) {
  std::vector<FramePose> poses(2);
  poses[0].geodetic = Geodetic{47.0, 8.0, 30.0};
  poses[0].t = 0;
  poses[1].geodetic = Geodetic{47.001, 8.0, 30.0};
  poses[1].t = 1;
  const TelemetryTrack track("t", poses, true);
  auto first = geoFrameFor(track);
  ASSERT_TRUE(first);
  EXPECT_DOUBLE_EQ(first->originLat(), 47.0);
  auto home = geoFrameFor(track, HomePoint{46.999, 8.0, std::nullopt});
  ASSERT_TRUE(home);
  EXPECT_DOUBLE_EQ(home->originLat(), 46.999);
  TelemetryTrack resolved = track;
  resolved.resolve(home);
  EXPECT_NEAR(resolved.poses()[0].p_W->y(), 111.2, 0.2);
  // ENU-only telemetry has no geodetic anchor.
  std::vector<FramePose> enu(1);
  enu[0].p_W = Vec3(1, 2, 3);
  EXPECT_FALSE(geoFrameFor(TelemetryTrack("e", enu, false)));
}
