// `gapf run` on the bundled sample with its telemetry rewritten in each DJI SRT dialect (the
// converter is this test's): the fused obstacles agree within 1 cm with those from the original
// SRT. Every 4th frame (10 of 40) keeps the 8 runs near a minute on 2 cores.
#include "gapf_cli.hpp"
#include "sample_run.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace gapf::testing;  // the shared test helpers (tests/support, tests/<module>/*.hpp)

namespace {


// One block of the sample's SRT, as text fields (so that every dialect carries the same digits).
struct SampleBlock {
  int number = 0;
  std::string timecode, date, lat, lon, rel_alt, abs_alt, yaw, pitch, roll;
};

std::vector<SampleBlock> readSample() {
  const std::string text = slurp(kSample / "telemetry.srt");
  const std::regex block(
      R"((\d+)\n(\d\d:\d\d:\d\d,\d{3} --> \d\d:\d\d:\d\d,\d{3})\n[^\n]*\n([^\n]+)\n[^\n]*\[latitude: ([-0-9.]+)\] \[longitude: ([-0-9.]+)\] )"
      R"(\[rel_alt: ([-0-9.]+) abs_alt: ([-0-9.]+)\] \[gb_yaw: ([-0-9.]+) gb_pitch: ([-0-9.]+) gb_roll: ([-0-9.]+)\])");
  std::vector<SampleBlock> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), block); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out.push_back({std::stoi(m[1]), m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10]});
  }
  return out;
}

struct Dialect {
  std::string name;
  std::function<std::string(const SampleBlock&)> body;  // the block's text after its number line
  std::string extra_args;                               // e.g. --pose for a dialect without gimbal angles
  bool crlf = false, bom = false;
  std::function<std::string(std::string)> damage;       // optional: N/A blocks, a cut end
  std::string altitude_field;
};

std::string replaceAll(std::string s, const std::string& a, const std::string& b) {
  for (std::size_t p = 0; (p = s.find(a, p)) != std::string::npos; p += b.size()) s.replace(p, a.size(), b);
  return s;
}

std::string writeSrt(const std::vector<SampleBlock>& blocks, const Dialect& d) {
  std::string s;
  for (const auto& b : blocks) s += std::to_string(b.number) + "\n" + d.body(b) + "\n\n";
  if (d.damage) s = d.damage(s);
  if (d.crlf) s = replaceAll(s, "\n", "\r\n");
  if (d.bom) s = "\xEF\xBB\xBF" + s;
  return s;
}


// Numbers within `tol`, everything else equal; "wgs84" (derived from the same ENU) is skipped.
void expectSameObstacles(const json& a, const json& b, double tol, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (auto it = a[i].begin(); it != a[i].end(); ++it) {
      if (it.key() == "wgs84") continue;
      ASSERT_TRUE(b[i].contains(it.key())) << what << " obstacle " << i << " " << it.key();
      const json& x = it.value();
      const json& y = b[i][it.key()];
      if (x.is_number()) {
        EXPECT_NEAR(x.get<double>(), y.get<double>(), tol) << what << " obstacle " << i << " " << it.key();
      } else if (x.is_array() && !x.empty() && x[0].is_number()) {
        ASSERT_EQ(x.size(), y.size());
        for (std::size_t k = 0; k < x.size(); ++k)
          EXPECT_NEAR(x[k].get<double>(), y[k].get<double>(), tol) << what << " obstacle " << i << " " << it.key() << "[" << k << "]";
      } else {
        EXPECT_EQ(x, y) << what << " obstacle " << i << " " << it.key();
      }
    }
  }
}

}  // namespace

TEST(RunSrtDialects, EveryDialectGivesTheSameObstacles) {
  ASSERT_TRUE(fs::exists(kModel)) << kModel;
  const auto blocks = readSample();
  ASSERT_EQ(blocks.size(), 40u) << "the converter's pattern no longer matches the sample's SRT";
  const json mission = readJson(kMission);
  const std::string home_lat = std::to_string(mission["home"]["lat"].get<double>());
  const std::string home_lon = std::to_string(mission["home"]["lon"].get<double>());
  const std::string pose = "--pose 30," + blocks[0].pitch + "," + blocks[0].yaw;  // angles for dialects without a gimbal

  const std::vector<Dialect> dialects = {
      {"air2-bracket-spaced",
       [](const SampleBlock& b) {
         return b.timecode + "\n<font size=\"28\">FrameCnt : " + std::to_string(b.number) + ", DiffTime : 500ms\n" + b.date +
                "\n[iso : 100] [latitude : " + b.lat + "] [longitude : " + b.lon + "] [altitude: " + b.rel_alt + "] [gb_yaw : " +
                b.yaw + " gb_pitch : " + b.pitch + " gb_roll : " + b.roll + "] </font>";
       },
       "", false, false, nullptr, "altitude"},
      {"mavic2-above-sea-level",  // [altitude:] of the Mavic 2 firmware: the ground from the mission's home (488 m)
       [](const SampleBlock& b) {
         return b.timecode + "\n<font size=\"36\">FrameCnt : " + std::to_string(b.number) + ", DiffTime : 500ms\n" + b.date +
                "\n[latitude : " + b.lat + "] [longtitude : " + b.lon + "] [altitude: " + b.abs_alt + "] [gb_yaw: " + b.yaw +
                " gb_pitch: " + b.pitch + " gb_roll: " + b.roll + "] </font>";
       },
       "", true, true, nullptr, "altitude"},
      {"mavic2-no-timecode",  // time from the date line; no altitude in the file: --altitude
       [](const SampleBlock& b) {
         return b.date + ",500,000\n[latitude : " + b.lat + "] [longtitude : " + b.lon + "] [iso : 100] [gb_yaw: " + b.yaw +
                " gb_pitch: " + b.pitch + " gb_roll: " + b.roll + "]";
       },
       "--altitude 30", true, false, nullptr, "--altitude"},
      {"phantom4",
       [](const SampleBlock& b) {
         return b.timecode + "\nF/2.8, SS 1000, ISO 100, EV 0, GPS (" + b.lon + ", " + b.lat + ", 18), D 10.00m, H " + b.rel_alt +
                "m, H.S 0.00m/s, V.S 0.00m/s, F.PRY (0.0\xB0, 0.0\xB0, " + b.yaw + "\xB0), G.PRY (" + b.pitch + "\xC2\xB0, " + b.roll +
                "\xC2\xB0, " + b.yaw + "\xC2\xB0)";  // Latin-1 and UTF-8 degree signs
       },
       "", true, false, nullptr, "H"},
      {"mavic-pro-barometer",
       [&](const SampleBlock& b) {
         return b.timecode + "\nHOME(" + home_lon + "," + home_lat + ") 2024.06.01 10:00:00\nGPS(" + b.lon + "," + b.lat +
                ",16) BAROMETER:" + b.rel_alt + "\nISO:100 Shutter:60 EV: Fnum:2.2 ";
       },
       pose, true, true, nullptr, "BAROMETER"},
      {"old-format-hb-with-gaps",  // blocks 2 and 3 (frames 1, 2: not used at every 4th frame) N/A, the file cut
       [](const SampleBlock& b) {
         const bool na = b.number == 2 || b.number == 3;
         return b.timecode + "\nGPS(" + (na ? std::string("N/A,N/A") : b.lon + "," + b.lat) + ",16) Hb:" + b.rel_alt + " Hs:" +
                b.rel_alt + "\nISO:100 TV:60 EV: 0 IR:F2.8";
       },
       pose, false, false, [](std::string s) { return s + "41\n00:00:20,000 --> 00:00:20,500\nGPS(8.54"; }, "Hb"},
      {"matrice300",
       [](const SampleBlock& b) {
         return b.timecode + "\n<font size=\"28\">SrtCnt : " + std::to_string(b.number) + ", DiffTime : 500ms\n" + b.date +
                "\nGPS(" + b.lat + "," + b.lon + "," + b.abs_alt + "M) BAROMETER:" + b.rel_alt + "M</font>";
       },
       pose, false, false, nullptr, "BAROMETER"},
  };

  const fs::path dir = fs::temp_directory_path() / ("gapf-srt-dialects-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string common = " --input " + kSample.string() + " --model " + kModel.string() + " --mission " + kMission.string() +
                             " --frame-step 4 --quiet --no-timings --force";
  const auto ref = runGapf("run --telemetry " + (kSample / "telemetry.srt").string() + " --out " + (dir / "ref").string() + common);
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  const json ref_obstacles = readJson(dir / "ref/flight-01/obstacles.json")["obstacles"];
  ASSERT_GE(ref_obstacles.size(), 5u);
  for (const auto& d : dialects) {
    SCOPED_TRACE(d.name);
    const fs::path srt = dir / (d.name + ".SRT");
    {
      std::ofstream out(srt, std::ios::binary);
      out << writeSrt(blocks, d);
    }
    const fs::path out = dir / d.name;
    const auto r = runGapf("run --telemetry " + srt.string() + " --out " + out.string() + " " + d.extra_args + common);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    expectSameObstacles(ref_obstacles, readJson(out / "flight-01/obstacles.json")["obstacles"], 0.01, d.name);
    const json tel = readJson(out / "flight-01/path.json")["telemetry"];
    EXPECT_EQ(tel["altitude_reference"]["field"], d.altitude_field) << tel.dump();
    if (!d.extra_args.empty() && d.extra_args.rfind("--pose", 0) == 0) EXPECT_EQ(tel["angle_sources"]["pitch"]["--pose"], 10) << tel.dump();
    else EXPECT_EQ(tel["angle_sources"]["pitch"]["gimbal"], 10) << tel.dump();
    if (d.damage) {
      EXPECT_EQ(tel["blocks_skipped"]["count"], 3) << tel.dump();  // blocks 2, 3 and the cut block 41
      EXPECT_EQ(tel["blocks_skipped"]["first"][0]["block"], 2) << tel.dump();
    }
    // The track beside path.json: one row per frame used.
    const std::string csv = slurp(out / "flight-01/track.csv");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 11) << csv.substr(0, 300);
    EXPECT_TRUE(fs::exists(out / "flight-01/track.geojson"));
  }
  // Without --altitude, the no-timecode dialect is refused naming "altitude" (exit 2).
  const auto no_alt = runGapf("run --telemetry " + (dir / "mavic2-no-timecode.SRT").string() + " --out " + (dir / "x").string() + common);
  EXPECT_EQ(no_alt.exit_code, 2) << no_alt.output;
  EXPECT_NE(no_alt.output.find("altitude"), std::string::npos) << no_alt.output;
  fs::remove_all(dir);
}
