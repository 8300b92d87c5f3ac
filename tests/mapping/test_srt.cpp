// DJI SRT telemetry: every fixture in tests/data/dji-srt/ parses (times increasing,
// lat/lon in range) or fails with a clear message; the format variants of the SPEC parse.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/telemetry.hpp"

#include "error_of.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

using namespace gapf;
using namespace gapf::mapping;
namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::path(GAPF_TEST_DATA_DIR) / "dji-srt";

std::string errorOf(const std::function<void()>& f) { return gapf::testing::errorOf<gapf::InputError>(f); }

bool isSrt(const fs::path& p) {
  std::string ext = p.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".srt";
}

}  // namespace

TEST(Srt, EveryFixtureParsesOrFailsClearly) {
  ASSERT_TRUE(fs::is_directory(kDir)) << kDir;
  int parsed = 0, failed = 0;
  for (const auto& entry : fs::directory_iterator(kDir)) {
    if (!isSrt(entry.path())) continue;
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    // broken_incomplete.SRT, cut off in its last block, parses (the cut block is
    // skipped and counted; Srt.BrokenFixturesGiveClearErrors checks it and the strict mode).
    const bool broken = name == "broken_empty.SRT";
    try {
      const TelemetryTrack t = loadSrt(entry.path());
      EXPECT_FALSE(broken) << "a broken fixture parsed";
      ++parsed;
      ASSERT_GE(t.poses().size(), 2u);
      EXPECT_TRUE(t.hasTime());
      for (std::size_t i = 0; i < t.poses().size(); ++i) {
        const FramePose& p = t.poses()[i];
        ASSERT_TRUE(p.geodetic);
        EXPECT_LE(std::abs(p.geodetic->lat_deg), 90.0);
        EXPECT_LE(std::abs(p.geodetic->lon_deg), 180.0);
        EXPECT_FALSE(p.geodetic->lat_deg == 0.0 && p.geodetic->lon_deg == 0.0);
        EXPECT_TRUE(std::isfinite(p.geodetic->alt_m));
        if (i > 0) {
          EXPECT_GT(p.t, t.poses()[i - 1].t);
          EXPECT_GT(p.index, t.poses()[i - 1].index);
        }
      }
      // The track resolves into W (origin: its HOME or its first position).
      TelemetryTrack resolved = t;
      resolved.resolve(geoFrameFor(t));
      for (const auto& p : resolved.poses()) ASSERT_TRUE(p.p_W && p.p_W->allFinite());
    } catch (const gapf::InputError& e) {
      ++failed;
      EXPECT_TRUE(broken) << "a good fixture failed: " << e.what();
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << "message must name the file: " << e.what();
    }
  }
  EXPECT_EQ(parsed, 5);
  EXPECT_EQ(failed, 1);
}

TEST(Srt, BracketFormatAir2s) {
  const auto t = loadSrt(kDir / "air2s.srt");
  ASSERT_EQ(t.poses().size(), 17u);
  const FramePose& p = t.poses().front();
  EXPECT_EQ(p.index, 1);
  EXPECT_DOUBLE_EQ(p.t, 0.0);
  EXPECT_DOUBLE_EQ(p.geodetic->lat_deg, 41.424724);
  EXPECT_DOUBLE_EQ(p.geodetic->lon_deg, 2.234156);
  EXPECT_DOUBLE_EQ(p.geodetic->alt_m, 117.0);
  EXPECT_EQ(p.geodetic->alt_ref, AltitudeRef::RelativeToHome);
  EXPECT_NEAR(t.poses()[1].t, 0.033, 1e-9);
  EXPECT_NEAR(t.poses().back().t, 0.533, 1e-9);
  EXPECT_FALSE(p.heading_from_telemetry);
  EXPECT_FALSE(p.pitch_from_telemetry);
  EXPECT_DOUBLE_EQ(p.pitch_deg, -90.0);  // the documented default
}

TEST(Srt, OldGpsFormatIsLongitudeFirst) {
  const auto t = loadSrt(kDir / "mavic_pro.SRT");
  ASSERT_EQ(t.poses().size(), 468u);
  const FramePose& p = t.poses().front();
  EXPECT_DOUBLE_EQ(p.geodetic->lon_deg, 149.0251);
  EXPECT_DOUBLE_EQ(p.geodetic->lat_deg, -20.2533);
  EXPECT_DOUBLE_EQ(p.geodetic->alt_m, 1.9);  // BAROMETER: height above home
  EXPECT_DOUBLE_EQ(p.t, 1.0);
  ASSERT_TRUE(t.home);
  EXPECT_DOUBLE_EQ(t.home->lon_deg, 149.0251);
  EXPECT_DOUBLE_EQ(t.home->lat_deg, -20.2532);
  // HOME is W's origin: the first position is 0.0001 deg (about 11 m) south of it.
  const auto geo = geoFrameFor(t);
  ASSERT_TRUE(geo);
  EXPECT_DOUBLE_EQ(geo->originLat(), -20.2532);
  const Vec3 p_W = geo->toEnu(*p.geodetic);
  EXPECT_NEAR(p_W.y(), -11.06, 0.05);
  EXPECT_NEAR(p_W.x(), 0.0, 1e-6);
  EXPECT_NEAR(p_W.z(), 1.9, 1e-3);
}

TEST(Srt, PhantomFormatWithHeight) {
  const auto t = loadSrt(kDir / "p4p_sample.SRT");
  ASSERT_EQ(t.poses().size(), 5u);
  EXPECT_DOUBLE_EQ(t.poses()[0].geodetic->lon_deg, 8.2090);
  EXPECT_DOUBLE_EQ(t.poses()[0].geodetic->lat_deg, 47.4692);
  EXPECT_DOUBLE_EQ(t.poses()[0].geodetic->alt_m, 45.60);  // "H 45.60m", not "H.S 0.00m/s"
  EXPECT_DOUBLE_EQ(t.poses()[4].t, 4.0);
}

TEST(Srt, BrokenFixturesGiveClearErrors) {
  auto e = errorOf([] { loadSrt(kDir / "broken_empty.SRT"); });
  EXPECT_NE(e.find("broken_empty.SRT"), std::string::npos) << e;
  EXPECT_NE(e.find("empty"), std::string::npos) << e;

  // Cut off in its last block (block 20, line 115): skipped, counted, the 19 complete blocks kept.
  const auto t = loadSrt(kDir / "broken_incomplete.SRT");
  EXPECT_EQ(t.poses().size(), 19u);
  EXPECT_DOUBLE_EQ(t.poses().front().geodetic->lat_deg, -34.7383);
  ASSERT_EQ(t.info.skipped.size(), 1u);
  EXPECT_EQ(t.info.skipped[0].number, 20);
  EXPECT_EQ(t.info.skipped[0].line, 115);
  EXPECT_EQ(t.info.blocks_total, 20);

  // The strict mode keeps the old failure.
  SrtConfig strict;
  strict.allow_truncated_last_block = false;
  e = errorOf([&] { loadSrt(kDir / "broken_incomplete.SRT", strict); });
  EXPECT_NE(e.find("broken_incomplete.SRT:115"), std::string::npos) << e;  // the last block's line
  EXPECT_NE(e.find("block 20"), std::string::npos) << e;
  EXPECT_NE(e.find("cut off mid-block"), std::string::npos) << e;

  e = errorOf([] { loadSrt(kDir / "no_such_file.SRT"); });
  EXPECT_NE(e.find("no_such_file.SRT"), std::string::npos) << e;
}

TEST(Srt, RelAltMisspelledKeysAndAttitude) {
  const std::string text =
      "1\r\n00:00:00,000 --> 00:00:00,033\r\n"
      "<font size=\"28\">FrameCnt: 1, DiffTime: 33ms\r\n"
      "[iso: 100] [latitude: 59.302335] [longtitude: 18.203059] [rel_alt: 1.300 abs_alt: 132.860] "
      "[gb_yaw: -10.5 gb_pitch: -42.0 gb_roll: 0.0] </font>\r\n\r\n"
      "2\r\n00:00:00,033 --> 00:00:00,066\r\n"
      "F/2.8, SS 1000.0, ISO 100, EV 0, GPS (18.2031, 59.3024, 20), D 12.34m, H 5.60m, H.S 0.00m/s, "
      "F.PRY (-2.3\xC2\xB0, 1.5\xC2\xB0, 45.6\xC2\xB0), G.PRY (-30.0\xC2\xB0, 0.0\xC2\xB0, 47.5\xC2\xB0)\r\n\r\n"
      "3\r\n00:00:00,066 --> 00:00:00,100\r\n"
      "GPS(18.2032,59.3025,20) BAROMETER:6.1 F.PRY (0.0, 0.0, 90.0)\r\n";
  const auto t = parseSrt(text, "inline.srt");
  ASSERT_EQ(t.poses().size(), 3u);
  const auto& a = t.poses()[0];
  EXPECT_DOUBLE_EQ(a.geodetic->lon_deg, 18.203059);  // 'longtitude' accepted
  EXPECT_DOUBLE_EQ(a.geodetic->alt_m, 1.3);          // rel_alt preferred over abs_alt
  EXPECT_EQ(a.geodetic->alt_ref, AltitudeRef::RelativeToHome);
  EXPECT_DOUBLE_EQ(a.heading_deg, 349.5);
  EXPECT_DOUBLE_EQ(a.pitch_deg, -42.0);
  EXPECT_TRUE(a.heading_from_telemetry && a.pitch_from_telemetry);
  const auto& b = t.poses()[1];
  EXPECT_DOUBLE_EQ(b.geodetic->lat_deg, 59.3024);
  EXPECT_DOUBLE_EQ(b.geodetic->alt_m, 5.6);
  EXPECT_DOUBLE_EQ(b.heading_deg, 47.5);  // gimbal yaw wins over aircraft yaw
  EXPECT_DOUBLE_EQ(b.pitch_deg, -30.0);
  const auto& c = t.poses()[2];
  EXPECT_DOUBLE_EQ(c.heading_deg, 90.0);  // aircraft yaw when there is no gimbal
  EXPECT_FALSE(c.pitch_from_telemetry);
  EXPECT_DOUBLE_EQ(c.geodetic->alt_m, 6.1);
}

TEST(Srt, AbsoluteAltitudeOnlyNeedsTheGround) {
  const std::string text =
      "1\n00:00:00,000 --> 00:00:01,000\n[latitude: 10.0] [longitude: 20.0] [abs_alt: 150.0]\n\n"
      "2\n00:00:01,000 --> 00:00:02,000\n[latitude: 10.0001] [longitude: 20.0] [abs_alt: 170.0]\n";
  auto t = parseSrt(text, "abs.srt");
  EXPECT_EQ(t.poses()[0].geodetic->alt_ref, AltitudeRef::Absolute);
  // Default: the recording starts on the ground, so the first altitude is the ground's.
  auto geo = geoFrameFor(t);
  t.resolve(geo);
  EXPECT_NEAR(t.poses()[0].p_W->z(), 0.0, 1e-6);
  EXPECT_NEAR(t.poses()[1].p_W->z(), 20.0, 1e-3);
  // A home point with its ground altitude wins.
  auto t2 = parseSrt(text, "abs.srt");
  t2.resolve(geoFrameFor(t2, HomePoint{10.0, 20.0, 100.0}));
  EXPECT_NEAR(t2.poses()[0].p_W->z(), 50.0, 1e-6);
}

TEST(Srt, MalformedInputNamesTheLine) {
  // A block without a position beside good ones is skipped; a file without any fails.
  const auto one = parseSrt("1\n00:00:00,000 --> 00:00:01,000\nhello world\n\n2\n00:00:01,000 --> 00:00:02,000\n[latitude: 1] [longitude: 2] [altitude: 3]\n", "s.srt");
  EXPECT_EQ(one.poses().size(), 1u);
  ASSERT_EQ(one.info.skipped.size(), 1u);
  EXPECT_EQ(one.info.skipped[0].reason, "no GPS position");
  auto e = errorOf([] { parseSrt("1\n00:00:00,000 --> 00:00:01,000\nhello world\n\n", "s.srt"); });
  EXPECT_NE(e.find("s.srt:1"), std::string::npos) << e;
  EXPECT_NE(e.find("GPS position"), std::string::npos) << e;

  e = errorOf([] { parseSrt("1\n00:00:00,000 to 00:00:01,000\n[latitude: 1]\n", "s.srt"); });
  EXPECT_NE(e.find("s.srt:2"), std::string::npos) << e;
  EXPECT_NE(e.find("HH:MM:SS,mmm"), std::string::npos) << e;

  e = errorOf([] { parseSrt("one\n00:00:00,000 --> 00:00:01,000\n", "s.srt"); });
  EXPECT_NE(e.find("s.srt:1: expected a subtitle block number"), std::string::npos) << e;

  const std::string two_blocks_back_in_time =
      "1\n00:00:05,000 --> 00:00:06,000\n[latitude: 1] [longitude: 2] [altitude: 3]\n\n"
      "2\n00:00:04,000 --> 00:00:05,000\n[latitude: 1] [longitude: 2] [altitude: 3]\n";
  e = errorOf([&] { parseSrt(two_blocks_back_in_time, "s.srt"); });
  EXPECT_NE(e.find("s.srt:5"), std::string::npos) << e;
  EXPECT_NE(e.find("not after"), std::string::npos) << e;

  e = errorOf([] { parseSrt("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 95.0] [longitude: 2] [altitude: 3]\n", "s.srt"); });
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;

  e = errorOf([] { parseSrt("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 4.x] [longitude: 2] [altitude: 3]\n", "s.srt"); });
  EXPECT_NE(e.find("latitude is not a finite number"), std::string::npos) << e;

  e = errorOf([] { parseSrt("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 4] [longitude: 2]\n\n2\n00:00:01,000 --> 00:00:02,000\n[latitude: 4] [longitude: 2]\n", "s.srt"); });
  EXPECT_NE(e.find("no altitude"), std::string::npos) << e;
}

TEST(Srt, BlocksWithoutAFixAreDropped) {
  const std::string text =
      "1\n00:00:00,000 --> 00:00:01,000\nGPS(0.0,0.0,0) BAROMETER:0.0\n\n"
      "2\n00:00:01,000 --> 00:00:02,000\nGPS(8.5,47.3,12) BAROMETER:2.0\n\n"
      "3\n00:00:02,000 --> 00:00:03,000\nGPS(8.5001,47.3,12) BAROMETER:3.0\n";
  const auto t = parseSrt(text, "fix.srt");
  ASSERT_EQ(t.poses().size(), 2u);
  EXPECT_EQ(t.poses()[0].index, 2);
  SrtConfig strict;
  strict.skip_no_fix = false;
  EXPECT_NE(errorOf([&] { parseSrt(text, "fix.srt", strict); }).find("no GPS fix"), std::string::npos);
}

TEST(Srt, VideoFramesMapToBlocksByTime) {
  auto t = loadSrt(kDir / "mavic_pro.SRT");  // one block per second, from t = 1 s
  t.resolve(geoFrameFor(t));
  // 30 fps video: frame 45 is at 1.5 s, half-way between blocks 1 and 2.
  const auto p = t.videoFrame(45, 30.0);
  ASSERT_TRUE(p.p_W);
  const Vec3 mid = 0.5 * (*t.poses()[0].p_W + *t.poses()[1].p_W);
  EXPECT_NEAR((*p.p_W - mid).norm(), 0.0, 1e-9);
  EXPECT_EQ(p.index, 45);
  EXPECT_TRUE(t.findIndex(3).has_value());
  EXPECT_EQ(t.findIndex(3)->index, 3);
  // Far beyond the recording: no pose, and the throwing variant says why.
  EXPECT_FALSE(t.forVideoFrame(30 * 1000, 30.0));
  const auto e = errorOf([&] { t.videoFrame(30 * 1000, 30.0); });
  EXPECT_NE(e.find("mavic_pro.SRT"), std::string::npos) << e;
  EXPECT_NE(e.find("outside the telemetry's time span"), std::string::npos) << e;
}
