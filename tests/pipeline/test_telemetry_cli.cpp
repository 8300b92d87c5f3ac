// `gapf telemetry`: a pose file or DJI SRT alone to a camera track (CSV, GeoJSON, KML), and its
// exit-2 messages (no position: "GPS position"; positions without altitude: "altitude").
#include "gapf_cli.hpp"
#include "sample_run.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;
using gapf::testing::runGapf;
using gapf::testing::slurp;

namespace {
const fs::path kData = fs::path(GAPF_TEST_DATA_DIR) / "dji-srt-parser";
using gapf::testing::kSample;

class TelemetryCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("gapf-telemetry-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};
}  // namespace

TEST_F(TelemetryCli, SrtWithNaBlocksToCsvGeoJsonKml) {
  const std::string in = (kData / "mavic_pro_buggy.SRT").string();
  auto r = runGapf("telemetry --input " + in + " --out " + (dir_ / "t.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("16 of 546 blocks skipped"), std::string::npos) << r.output;
  const std::string csv = slurp(dir_ / "t.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "frame,time_s,lat,lon,alt_m,e_m,n_m,u_m,yaw_deg,pitch_deg,roll_deg,source_block,interpolated");
  // 546 blocks, all between good ones: 530 read + 16 interpolated rows.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 547);
  EXPECT_NE(csv.find("\n15,15.000,"), std::string::npos);
  EXPECT_NE(csv.find(",15,yes\n"), std::string::npos);
  EXPECT_NE(csv.find(",14,no\n"), std::string::npos);

  r = runGapf("telemetry --input " + in + " --out " + (dir_ / "t.geojson").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json g = json::parse(slurp(dir_ / "t.geojson"));
  ASSERT_EQ(g["features"].size(), 547u);
  EXPECT_EQ(g["features"][0]["geometry"]["type"], "LineString");
  EXPECT_EQ(g["features"][0]["geometry"]["coordinates"].size(), 546u);
  EXPECT_NEAR(g["features"][1]["geometry"]["coordinates"][0].get<double>(), -1.2218, 1e-9);  // [lon, lat, U]
  EXPECT_NEAR(g["features"][1]["geometry"]["coordinates"][1].get<double>(), 42.4668, 1e-9);

  r = runGapf("telemetry --input " + in + " --format kml --out " + (dir_ / "t.out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string kml = slurp(dir_ / "t.out");
  EXPECT_NE(kml.find("<LineString>"), std::string::npos);
  EXPECT_NE(kml.find("-1.22180000,42.46680000,"), std::string::npos);
}

TEST_F(TelemetryCli, PoseFileAndExitCodes) {
  auto r = runGapf("telemetry --input " + (kSample / "poses.jsonl").string() + " --out " + (dir_ / "p.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  const std::string csv = slurp(dir_ / "p.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 41);
  EXPECT_NE(csv.find("frame_0000.jpg,0.000,"), std::string::npos) << csv.substr(0, 300);

  r = runGapf("telemetry --input " + (kData / "mavic_air.SRT").string() + " --out " + (dir_ / "a.csv").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("mavic_air.SRT:1:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPS position"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "a.csv"));

  r = runGapf("telemetry --input " + (kData / "mavic_2_style.SRT").string() + " --out " + (dir_ / "m.csv").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("altitude"), std::string::npos) << r.output;
  r = runGapf("telemetry --input " + (kData / "mavic_2_style.SRT").string() + " --altitude 30 --out " + (dir_ / "m.csv").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;

  r = runGapf("telemetry --input " + (kData / "p4p_sample.SRT").string() + " --format gpx --out " + (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--format"), std::string::npos) << r.output;
}

// GDAL (Debian gdal-bin's ogrinfo, as tests/pipeline/test_export_gdal.cpp) opens both track
// formats: one LineString feature plus one point per block.
TEST_F(TelemetryCli, GdalOpensTheGeoJsonAndKmlTracks) {
  if (std::system("command -v ogrinfo > /dev/null 2>&1") != 0) {
    FAIL() << "ogrinfo not found on PATH: install the Debian package gdal-bin (apt-get install -y gdal-bin)";
  }
  for (const char* ext : {"geojson", "kml"}) {
    SCOPED_TRACE(ext);
    const fs::path out = dir_ / (std::string("rtk.") + ext);
    const auto r = runGapf("telemetry --input " + (kData / "p4_rtk.SRT").string() + " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    FILE* p = popen(("ogrinfo -ro -so -al " + out.string() + " 2>&1").c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string info;
    char buf[512];
    while (fgets(buf, sizeof buf, p)) info += buf;
    pclose(p);
    EXPECT_NE(info.find("Feature Count: 56"), std::string::npos) << info;  // 55 blocks + the line
  }
}
