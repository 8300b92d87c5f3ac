// DJI SRT dialects and damage, on hand-made files: the Matrice 300 order, N/A gaps interpolated,
// encodings, the Mavic 2 style without timecodes, the exit-2 rules (no position, no altitude),
// altitude references and angle sources.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/telemetry.hpp"

#include "error_of.hpp"

#include <gtest/gtest.h>

#include <functional>

using namespace gapf;
using namespace gapf::mapping;
std::string errorOf(const std::function<void()>& f) { return gapf::testing::errorOf<gapf::InputError>(f); }

namespace {

std::string block(int n, double t0, const std::string& text) {
  auto tc = [](double t) {
    const int ms = static_cast<int>(std::lround(t * 1000.0));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%02d:%02d:%02d,%03d", ms / 3600000, ms / 60000 % 60, ms / 1000 % 60, ms % 1000);
    return std::string(buf);
  };
  return std::to_string(n) + "\n" + tc(t0) + " --> " + tc(t0 + 1.0) + "\n" + text + "\n\n";
}

}  // namespace

// GPS(lat, lon, altM): latitude first. Read the older way (longitude first), the position would
// be at latitude -6.1 / longitude 36.6 in Tanzania instead of Cadiz, Spain.
TEST(SrtDialects, Matrice300IsLatitudeFirst) {
  const std::string text = "1\n00:00:00,000 --> 00:00:00,033\n<font size=\"28\">SrtCnt : 1, DiffTime : 33ms\n"
                           "2023-04-01 10:00:00.123\nGPS(36.6146,-6.1120,61.5M) BAROMETER:12.3M\n</font>\n\n"
                           "2\n00:00:00,033 --> 00:00:00,066\nGPS(36.6147,-6.1121,61.6M) BAROMETER:12.4M\n";
  const auto t = parseSrt(text, "m300.srt");
  ASSERT_EQ(t.poses().size(), 2u);
  const Geodetic& g = *t.poses()[0].geodetic;
  EXPECT_DOUBLE_EQ(g.lat_deg, 36.6146);  // northern hemisphere (Europe)
  EXPECT_DOUBLE_EQ(g.lon_deg, -6.1120);  // west of Greenwich
  EXPECT_DOUBLE_EQ(g.alt_m, 12.3);       // BAROMETER: height above take-off, not the GPS 61.5 M
  EXPECT_EQ(g.alt_ref, AltitudeRef::RelativeToHome);
  EXPECT_EQ(t.info.altitude_field, "BAROMETER");
  // Without the barometer, the GPS altitude (above sea level) is used.
  const auto gps_only = parseSrt("1\n00:00:00,000 --> 00:00:01,000\nGPS(-33.9,18.4,40.0M)\n", "m30.srt");
  EXPECT_DOUBLE_EQ(gps_only.poses()[0].geodetic->lat_deg, -33.9);  // Cape Town, southern hemisphere
  EXPECT_DOUBLE_EQ(gps_only.poses()[0].geodetic->lon_deg, 18.4);
  EXPECT_EQ(gps_only.poses()[0].geodetic->alt_ref, AltitudeRef::Absolute);
  // The old dialect's integer third field (satellites) keeps longitude first.
  const auto old = parseSrt("1\n00:00:00,000 --> 00:00:01,000\nGPS(36.6146,-6.1120,12) BAROMETER:2.0\n", "old.srt");
  EXPECT_DOUBLE_EQ(old.poses()[0].geodetic->lat_deg, -6.1120);
  EXPECT_DOUBLE_EQ(old.poses()[0].geodetic->lon_deg, 36.6146);
}

// A gap of 3 N/A blocks: skipped with one warning, counted, and the frame on the middle one gets
// the time-interpolation of its good neighbours.
TEST(SrtDialects, NaGapIsSkippedCountedAndInterpolated) {
  std::string text;
  const double lat[] = {47.0, 47.0001, 0, 0, 0, 47.0005, 47.0006};
  for (int i = 0; i < 7; ++i) {
    const std::string pos = (i >= 2 && i <= 4) ? (i == 3 ? "GPS(n/a,n/a,4)" : "GPS(N/A,N/A,4)")
                                               : "GPS(8.0000," + std::to_string(lat[i]) + ",14)";
    text += block(i + 1, i * 1.0, pos + " BAROMETER:" + std::to_string(10.0 + i));
  }
  auto t = parseSrt(text, "gap.srt");
  ASSERT_EQ(t.poses().size(), 4u);
  ASSERT_EQ(t.info.skipped.size(), 3u);
  EXPECT_EQ(t.info.skipped[0].number, 3);
  EXPECT_EQ(t.info.skipped[2].number, 5);
  EXPECT_EQ(t.info.skipped[1].line, 13);
  EXPECT_NE(t.info.skipped[1].reason.find("N/A"), std::string::npos);
  t.resolve(geoFrameFor(t));
  const auto mid = t.findIndex(4);  // image frame 3 = block 4
  ASSERT_TRUE(mid && mid->p_W);
  EXPECT_TRUE(mid->interpolated);
  const FramePose a = *t.findIndex(2);
  const FramePose b = *t.findIndex(6);
  EXPECT_FALSE(a.interpolated);
  EXPECT_NEAR(mid->t, 3.0, 1e-12);
  const Vec3 expect = *a.p_W + (3.0 - a.t) / (b.t - a.t) * (*b.p_W - *a.p_W);  // s = 1/2
  EXPECT_NEAR((*mid->p_W - expect).norm(), 0.0, 1e-9);
  EXPECT_NEAR(mid->geodetic->lat_deg, 47.0001 + 0.5 * 0.0004, 1e-12);
  EXPECT_NEAR(mid->geodetic->alt_m, 11.0 + 0.5 * 4.0, 1e-9);
  // A video frame in the gap is bridged the same way.
  const auto v = t.videoFrame(90, 30.0);  // t = 3 s
  EXPECT_TRUE(v.interpolated);
  EXPECT_NEAR((*v.p_W - expect).norm(), 0.0, 1e-9);
  // Before the first good block: no pose.
  EXPECT_FALSE(t.findIndex(0));
  // All N/A: fatal, naming the file and "GPS position".
  const auto e = errorOf([] { parseSrt(block(1, 0, "GPS(N/A,N/A,0) BAROMETER:0") + block(2, 1, "GPS(0.0,0.0,0) BAROMETER:0"), "nofix.srt"); });
  EXPECT_NE(e.find("nofix.srt:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("GPS position"), std::string::npos) << e;
}

TEST(SrtDialects, EncodingsGiveTheSameTrack) {
  const std::string clean =
      "1\n00:00:00,000 --> 00:00:01,000\nF/2.8, SS 100, GPS (8.2090, 47.4692, 18), D 49.21m, H 45.60m, "
      "F.PRY (-2.3\xC2\xB0, 1.5\xC2\xB0, 45.6\xC2\xB0), G.PRY (-30.0\xC2\xB0, 0.0\xC2\xB0, 47.5\xC2\xB0)\n\n"
      "2\n00:00:01,000 --> 00:00:02,000\nF/2.8, SS 100, GPS (8.2091, 47.4693, 18), D 49.21m, H 46.60m, "
      "F.PRY (-2.3\xC2\xB0, 1.5\xC2\xB0, 45.6\xC2\xB0), G.PRY (-31.0\xC2\xB0, 0.0\xC2\xB0, 48.5\xC2\xB0)\n";
  auto replaceAll = [](std::string s, const std::string& a, const std::string& b) {
    for (std::size_t p = 0; (p = s.find(a, p)) != std::string::npos; p += b.size()) s.replace(p, a.size(), b);
    return s;
  };
  const auto ref = parseSrt(clean, "clean.srt");
  ASSERT_EQ(ref.poses().size(), 2u);
  EXPECT_DOUBLE_EQ(ref.poses()[1].pitch_deg, -31.0);
  EXPECT_DOUBLE_EQ(ref.poses()[1].heading_deg, 48.5);
  const std::string variants[] = {
      replaceAll(clean, "\n", "\r\n"),                              // CRLF
      "\xEF\xBB\xBF" + replaceAll(clean, "\n", "\r\n"),             // UTF-8 BOM + CRLF
      replaceAll(clean, "\xC2\xB0", "\xB0"),                        // Latin-1 degree signs
      replaceAll(clean, "\xC2\xB0", "\xC3\x82\xC2\xB0"),            // mangled twice: "Â°"
      clean + "\n\n\n\r\n  \n",                                     // trailing blank lines
      replaceAll(clean, "\n", "\r"),                                // old Mac line ends
  };
  for (const auto& v : variants) {
    const auto t = parseSrt(v, "variant.srt");
    ASSERT_EQ(t.poses().size(), 2u);
    for (int i = 0; i < 2; ++i) {
      EXPECT_DOUBLE_EQ(t.poses()[i].geodetic->lat_deg, ref.poses()[i].geodetic->lat_deg);
      EXPECT_DOUBLE_EQ(t.poses()[i].geodetic->alt_m, ref.poses()[i].geodetic->alt_m);
      EXPECT_DOUBLE_EQ(t.poses()[i].pitch_deg, ref.poses()[i].pitch_deg);
      EXPECT_DOUBLE_EQ(t.poses()[i].t, ref.poses()[i].t);
    }
  }
  // Cut mid-block (mid-number even): the complete blocks stay, the cut one is counted.
  const std::size_t second = clean.find("2\n00:00:01");
  for (std::size_t cut : {clean.find("GPS (8.2091") + 14, clean.find("GPS (8.2091") + 4, second + 2, second + 9}) {
    SCOPED_TRACE(clean.substr(second, cut - second));
    const auto t = parseSrt(clean.substr(0, cut), "cut.srt");
    EXPECT_EQ(t.poses().size(), 1u);
    EXPECT_EQ(t.info.skipped.size(), 1u);
  }
}

TEST(SrtDialects, BracketVariants) {
  const std::string text =
      "1\n00:00:00,000 --> 00:00:00,040\n<font size=\"36\">FrameCnt : 1, DiffTime : 40ms\n2020-08-12 08:55:21,745,078\n"
      "[iso : 100] [latitude : -34.869950] [longtitude : -57.823395] [altitude: 74.725998] </font>\n\n"
      "2\n00:00:00,040 --> 00:00:00,080\n<font size=\"28\">SrtCnt : 2, DiffTime : 40ms\n"
      "[latitude: -34.869951] [longitude: -57.823396] [altitude: 20.5] [gb_yaw: -90.0 gb_pitch: -45.0 gb_roll: 1.0]</font>\n";
  const auto t = parseSrt(text, "b.srt");
  ASSERT_EQ(t.poses().size(), 1u);  // block 2's [altitude:] is of the other (relative) kind
  ASSERT_EQ(t.info.skipped.size(), 1u);
  EXPECT_NE(t.info.skipped[0].reason.find("altitude of another reference"), std::string::npos);
  EXPECT_EQ(t.poses()[0].geodetic->alt_ref, AltitudeRef::Absolute);  // Mavic 2 firmware ("longtitude")
  const auto air2 = parseSrt(text.substr(text.find("2\n00:00:00,040")), "air2.srt");
  EXPECT_EQ(air2.poses()[0].geodetic->alt_ref, AltitudeRef::RelativeToHome);
  EXPECT_DOUBLE_EQ(air2.poses()[0].heading_deg, 270.0);
  EXPECT_DOUBLE_EQ(air2.poses()[0].pitch_deg, -45.0);
  EXPECT_DOUBLE_EQ(air2.poses()[0].roll_deg, 1.0);
  EXPECT_EQ(air2.poses()[0].pitch_source, AngleSource::Gimbal);
  // Neither timecode nor date line: the time is the sum of DiffTime.
  const std::string difftime =
      "1\nDiffTime : 40ms [latitude: 1.0] [longitude: 2.0] [rel_alt: 3.0 abs_alt: 50.0]\n\n"
      "2\nDiffTime : 40ms [latitude: 1.0] [longitude: 2.0] [rel_alt: 3.5 abs_alt: 50.5]\n\n"
      "3\nDiffTime : 41ms [latitude: 1.0] [longitude: 2.0] [rel_alt: 4.0 abs_alt: 51.0]\n";
  const auto d = parseSrt(difftime, "d.srt");
  EXPECT_EQ(d.info.time_source, "DiffTime");
  EXPECT_NEAR(d.poses()[2].t, 0.081, 1e-9);
  EXPECT_DOUBLE_EQ(d.poses()[2].geodetic->alt_m, 4.0);
}

// Mavic 2 style: no timecode line, the time from the date line; positions without any altitude.
TEST(SrtDialects, Mavic2StyleNeedsTheAltitude) {
  const std::string text =
      "1\n2017.08.05 14:11:51,393,525,393,525\n[latitude : -20.2533] [longtitude : 149.0251] [iso : 100]\n\n"
      "2\n2017.08.05 14:11:52,393,525\n[latitude : -20.2534] [longtitude : 149.0252] [iso : 100]\n\n"
      "3\n2017.08.05 14:11:53,893,525\n[latitude : -20.2535] [longtitude : 149.0253] [iso : 100]\n";
  const auto e = errorOf([&] { parseSrt(text, "m2.srt"); });
  EXPECT_NE(e.find("m2.srt:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("altitude"), std::string::npos) << e;
  EXPECT_NE(e.find("--altitude"), std::string::npos) << e;
  SrtConfig cfg;
  cfg.altitude_m = 25.0;
  auto t = parseSrt(text, "m2.srt", cfg);
  ASSERT_EQ(t.poses().size(), 3u);
  EXPECT_EQ(t.info.time_source, "date line");
  EXPECT_DOUBLE_EQ(t.poses()[0].t, 0.0);
  EXPECT_NEAR(t.poses()[2].t, 2.5, 1e-6);
  EXPECT_DOUBLE_EQ(t.poses()[1].geodetic->alt_m, 25.0);
  EXPECT_EQ(groundReference(t, std::nullopt), "take-off (relative altitudes)");
  // No position anywhere: named "GPS position".
  const auto none = errorOf([] {
    parseSrt("1\n00:00:00,000 --> 00:00:00,039\n[iso : 100] [shutter : 1/240.0]\n\n2\n00:00:00,039 --> 00:00:00,079\n[iso : 100]\n", "air.srt");
  });
  EXPECT_NE(none.find("air.srt:1:"), std::string::npos) << none;
  EXPECT_NE(none.find("GPS position"), std::string::npos) << none;
}

TEST(SrtDialects, AltitudeReferencesAndAngleSources) {
  const std::string abs = block(1, 0, "[latitude: 10.0] [longitude: 20.0] [abs_alt: 150.0]") +
                          block(2, 1, "[latitude: 10.0001] [longitude: 20.0] [abs_alt: 170.0]");
  auto t = parseSrt(abs, "abs.srt");
  EXPECT_EQ(groundReference(t, std::nullopt), "first block taken as on the ground");
  EXPECT_EQ(groundReference(t, HomePoint{10.0, 20.0, std::nullopt}), "first block taken as on the ground");
  EXPECT_EQ(groundReference(t, HomePoint{10.0, 20.0, 100.0}), "--home ground altitude");
  auto t2 = t;
  t2.resolve(geoFrameFor(t2, HomePoint{10.0, 20.0, std::nullopt}));  // no ground altitude: the first block's
  EXPECT_NEAR(t2.poses()[1].p_W->z(), 20.0, 1e-3);
  // No attitude in the file: the defaults, or --pose's angles (source "--pose"), and the heading
  // from the direction of flight only when not given.
  const std::string plain = block(1, 0, "GPS(8.0,47.0,12) BAROMETER:5") + block(2, 1, "GPS(8.0,47.0002,12) BAROMETER:5") +
                            block(3, 2, "GPS(8.0,47.0003,12) BAROMETER:5 F.PRY (0.0, 0.0, -90.0)");
  auto d = parseSrt(plain, "plain.srt");
  d.resolve(geoFrameFor(d));
  EXPECT_EQ(d.poses()[0].pitch_source, AngleSource::Default);
  EXPECT_EQ(d.poses()[0].heading_source, AngleSource::Track);
  EXPECT_NEAR(d.poses()[0].heading_deg, 0.0, 1e-6);  // flying north
  EXPECT_EQ(d.poses()[2].heading_source, AngleSource::Aircraft);
  EXPECT_DOUBLE_EQ(d.poses()[2].heading_deg, 270.0);
  SrtConfig given;
  given.defaults.pitch_deg = -60.0;
  given.defaults.heading_deg = 45.0;
  given.defaults.given = true;
  auto g = parseSrt(plain, "plain.srt", given);
  g.resolve(geoFrameFor(g));
  EXPECT_EQ(g.poses()[0].pitch_source, AngleSource::Given);
  EXPECT_DOUBLE_EQ(g.poses()[0].pitch_deg, -60.0);
  EXPECT_EQ(g.poses()[0].heading_source, AngleSource::Given);
  EXPECT_DOUBLE_EQ(g.poses()[0].heading_deg, 45.0);
  EXPECT_EQ(g.poses()[2].heading_source, AngleSource::Aircraft);  // the file's yaw still wins
}

// A block with a broken field among good ones is skipped with the error as its reason (the
// reference reader would carry on too); the strict mode keeps the error. Times going back and
// lines where a block number should be stay fatal: the file's structure is gone.
TEST(SrtDialects, ABrokenBlockAmongGoodOnesIsSkipped) {
  const std::string text = block(1, 0, "GPS(8.0,47.0,12) BAROMETER:5") + block(2, 1, "GPS(8.0,47.0\xB0x1,12) BAROMETER:5") +
                           block(3, 2, "GPS(8.0,95.0,12) BAROMETER:5") + block(4, 3, "GPS(8.0,47.0003,12) BAROMETER:5");
  const auto t = parseSrt(text, "bad.srt");
  ASSERT_EQ(t.poses().size(), 2u);
  ASSERT_EQ(t.info.skipped.size(), 2u);
  EXPECT_NE(t.info.skipped[0].reason.find("bad.srt:7: GPS latitude is not a finite number"), std::string::npos) << t.info.skipped[0].reason;
  EXPECT_NE(t.info.skipped[1].reason.find("out of range"), std::string::npos) << t.info.skipped[1].reason;
  SrtConfig strict;
  strict.skip_bad_blocks = false;
  EXPECT_NE(errorOf([&] { parseSrt(text, "bad.srt", strict); }).find("bad.srt:7:"), std::string::npos);
  const auto back = errorOf([] { parseSrt(block(1, 5, "GPS(8.0,47.0,12) BAROMETER:5") + block(2, 1, "GPS(8.0,47.0,12) BAROMETER:5"), "back.srt"); });
  EXPECT_NE(back.find("back.srt:5:"), std::string::npos) << back;
}

TEST(SrtDialects, TheFirstBlockMayLackTheAltitude) {
  const auto t = parseSrt(block(1, 0, "GPS(8.0,47.0,12)") + block(2, 1, "GPS(8.0,47.0001,12) Hb:3.5 Hs:3.4") +
                              block(3, 2, "GPS(8.0,47.0002,12) Hb:4.5 Hs:4.4"),
                          "first.srt");
  ASSERT_EQ(t.poses().size(), 2u);
  EXPECT_EQ(t.info.altitude_field, "Hb");
  EXPECT_EQ(t.info.skipped.at(0).reason, "no altitude");
  EXPECT_DOUBLE_EQ(t.poses()[0].geodetic->alt_m, 3.5);
}
