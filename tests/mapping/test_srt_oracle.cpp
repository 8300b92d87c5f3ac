// gapf's SRT reader against the reference reader, the npm package dji_srt_parser 1.2.4 (MIT), on
// its own sample files (vendored in tests/data/dji-srt-parser/ with its LICENSE). The expected
// tracks there were written by make_expected.js (the peer's unsmoothed packets); this test only
// reads them. Where the peer is wrong (it fills N/A and cut-off positions in from the previous
// packet), the packets it marks as not read from the file are left out: those blocks must be
// skipped by gapf (mapping/README.md "Telemetry: the reference reader").
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/telemetry.hpp"

#include "error_of.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace gapf;
using namespace gapf::mapping;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kDir = fs::path(GAPF_TEST_DATA_DIR) / "dji-srt-parser";

json readJson(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return json::parse(ss.str());
}

std::vector<fs::path> expectedFiles() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kDir))
    if (e.path().filename().string().find(".expected.json") != std::string::npos) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

fs::path sampleOf(const fs::path& expected) {
  const std::string name = expected.filename().string();
  return kDir / readJson(expected).at("sample").get<std::string>();
}

}  // namespace

TEST(SrtOracle, EveryVendoredSampleAgreesWithThePeer) {
  const auto files = expectedFiles();
  ASSERT_GE(files.size(), 14u) << kDir;
  int compared_files = 0;
  std::size_t compared_blocks = 0;
  for (const auto& f : files) {
    const json exp = readJson(f);
    const fs::path srt = sampleOf(f);
    const std::string name = srt.filename().string();
    SCOPED_TRACE(name);
    const std::string result = exp.at("peer_result");
    if (result == "error") {  // empty files (or a lone block number): the peer refuses them too
      const auto e = gapf::testing::errorOf<gapf::InputError>([&] { loadSrt(srt); });
      EXPECT_NE(e.find(name + ":1: "), std::string::npos) << e;
      EXPECT_TRUE(e.find("empty SRT file") != std::string::npos || e.find("no block has a GPS position") != std::string::npos) << e;
      continue;
    }
    if (result == "no GPS") {  // the peer returns packets without any position
      const auto e = gapf::testing::errorOf<gapf::InputError>([&] { loadSrt(srt); });
      EXPECT_NE(e.find(name + ":"), std::string::npos) << e;
      EXPECT_NE(e.find("GPS position"), std::string::npos) << e;
      continue;
    }
    const json& packets = exp.at("packets");
    bool peer_has_alt = false;
    std::vector<const json*> usable;
    for (const auto& p : packets) {
      if (!p.at("peer_numeric_gps").get<bool>()) continue;
      usable.push_back(&p);
      peer_has_alt = peer_has_alt || !p.at("alt").is_null();
    }
    SrtConfig cfg;
    if (!peer_has_alt) {
      // No altitude in the file: gapf refuses it naming "altitude" unless --altitude is given.
      const auto e = gapf::testing::errorOf<gapf::InputError>([&] { loadSrt(srt); });
      EXPECT_NE(e.find("altitude"), std::string::npos) << e;
      EXPECT_NE(e.find(name + ":"), std::string::npos) << e;
      cfg.altitude_m = 42.0;
    }
    const TelemetryTrack t = loadSrt(srt, cfg);
    ASSERT_EQ(t.poses().size(), usable.size()) << "usable blocks: gapf " << t.poses().size() << ", peer " << usable.size();
    EXPECT_EQ(static_cast<std::size_t>(t.info.blocks_total) - t.info.skipped.size(), t.poses().size());
    for (std::size_t i = 0; i < usable.size(); ++i) {
      const json& p = *usable[i];
      const FramePose& g = t.poses()[i];
      SCOPED_TRACE("packet " + std::to_string(i) + " = block " + std::to_string(g.index));
      ASSERT_TRUE(g.geodetic);
      EXPECT_NEAR(g.geodetic->lat_deg, p.at("lat").get<double>(), 1e-6);
      EXPECT_NEAR(g.geodetic->lon_deg, p.at("lon").get<double>(), 1e-6);
      if (peer_has_alt) EXPECT_NEAR(g.geodetic->alt_m, p.at("alt").get<double>(), 0.01);
      else EXPECT_DOUBLE_EQ(g.geodetic->alt_m, 42.0);
      // Times: the timecode's start, or (no timecode) the date line from the first block's; the
      // peer keeps milliseconds, gapf microseconds too.
      EXPECT_NEAR(g.t, p.at("t_s").get<double>(), 1e-3);
      if (::testing::Test::HasFailure()) break;
    }
    ++compared_files;
    compared_blocks += usable.size();
  }
  EXPECT_EQ(compared_files, 11);  // 14 samples: 2 empty, 1 without positions
  RecordProperty("blocks_compared", static_cast<int>(compared_blocks));
}

// The dialect facts each sample shows (mapping/README.md table).
TEST(SrtOracle, DialectsAndAltitudeReferencesOfTheSamples) {
  struct Case {
    const char* file;
    const char* altitude_field;
    AltitudeRef ref;
    const char* time_source;
    std::size_t skipped;
    const char* dialect;  // the start of TelemetryInfo::dialect (mapping/README.md table)
  };
  const Case cases[] = {
      {"mavic_pro.SRT", "BAROMETER", AltitudeRef::RelativeToHome, "timecode", 0, "old Phantom / Mavic Pro"},
      {"old_format.SRT", "Hb", AltitudeRef::RelativeToHome, "timecode", 0, "old Phantom / Mavic Pro"},
      {"mavic_pro_buggy.SRT", "BAROMETER", AltitudeRef::RelativeToHome, "timecode", 16, "old Phantom / Mavic Pro"},
      {"p4_rtk.SRT", "H", AltitudeRef::RelativeToHome, "timecode", 0, "Phantom 4 / Mavic Mini"},
      {"mavic_mini.SRT", "H", AltitudeRef::RelativeToHome, "timecode", 0, "Phantom 4 / Mavic Mini"},
      {"m2zoom_first200.SRT", "altitude", AltitudeRef::Absolute, "timecode", 0, "bracket, Mavic 2"},
      {"broken_incomplete2.SRT", "altitude", AltitudeRef::Absolute, "timecode", 2, "bracket, Mavic 2"},  // block 3 cut mid-line, block 6 at the end
      {"broken_incomplete.SRT", "BAROMETER", AltitudeRef::RelativeToHome, "timecode", 1, "old Phantom / Mavic Pro"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const auto t = loadSrt(kDir / c.file);
    EXPECT_EQ(t.info.altitude_field, c.altitude_field);
    EXPECT_EQ(t.info.altitude_ref, c.ref);
    EXPECT_EQ(t.info.time_source, c.time_source);
    EXPECT_EQ(t.info.skipped.size(), c.skipped);
    EXPECT_EQ(t.info.dialect.rfind(c.dialect, 0), 0u) << t.info.dialect;
  }
  SrtConfig cfg;
  cfg.altitude_m = 30.0;
  const auto m2 = loadSrt(kDir / "mavic_2_style.SRT", cfg);
  EXPECT_EQ(m2.info.time_source, "date line");
  EXPECT_EQ(m2.info.altitude_field, "--altitude");
  EXPECT_NE(m2.info.dialect.find("no timecode line"), std::string::npos) << m2.info.dialect;
  // P4 RTK: gimbal angles from G.PRY (pitch, roll, yaw); its first block reads G.PRY (-24.4°, 0.0°, 110.4°).
  const auto rtk = loadSrt(kDir / "p4_rtk.SRT");
  EXPECT_DOUBLE_EQ(rtk.poses()[0].pitch_deg, -24.4);
  EXPECT_DOUBLE_EQ(rtk.poses()[0].heading_deg, 110.4);
  EXPECT_EQ(rtk.poses()[0].heading_source, AngleSource::Gimbal);
  ASSERT_TRUE(rtk.home);
  EXPECT_DOUBLE_EQ(rtk.home->lat_deg, -34.232707);
  EXPECT_DOUBLE_EQ(rtk.home->lon_deg, -58.847509);
  // The buggy Mavic Pro file: 16 N/A blocks, the first at block 15 (line 85).
  const auto buggy = loadSrt(kDir / "mavic_pro_buggy.SRT");
  EXPECT_EQ(buggy.info.skipped.front().number, 15);
  EXPECT_EQ(buggy.info.skipped.front().line, 85);
}
