// GDAL (Debian gdal-bin's ogrinfo) opens the GeoJSON and KML exports: feature counts, the path's
// coordinates, the obstacles' attributes.
#include "export_test_util.hpp"

#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <sstream>

namespace gapf::pipeline {
namespace {

std::string ogrinfo() {
  const std::string p = test::findProgram("ogrinfo");
  if (p.empty())
    ADD_FAILURE() << "ogrinfo not found on PATH: install the Debian package gdal-bin (apt-get install -y gdal-bin)";
  return p;
}

// "Layer name: X" ... "Feature Count: N" of `ogrinfo -al -so`.
std::map<std::string, int> featureCounts(const std::string& summary) {
  std::map<std::string, int> counts;
  std::string layer;
  std::istringstream in(summary);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("Layer name: ", 0) == 0) layer = line.substr(12);
    if (line.rfind("Feature Count: ", 0) == 0) counts[layer] = std::stoi(line.substr(15));
  }
  return counts;
}

// The vertices of the first "LINESTRING Z (...)" in `ogrinfo -al` output.
std::vector<Vec3> lineString(const std::string& dump) {
  std::vector<Vec3> out;
  const size_t at = dump.find("LINESTRING Z (");
  if (at == std::string::npos) return out;
  const size_t end = dump.find(')', at);
  std::istringstream in(dump.substr(at + 14, end - at - 14));
  std::string vertex;
  while (std::getline(in, vertex, ',')) {
    std::istringstream v(vertex);
    Vec3 p;
    v >> p.x() >> p.y() >> p.z();
    out.push_back(p);
  }
  return out;
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

struct Exported {
  PathDocument doc;
  Mission mission;
  std::filesystem::path file;
};

Exported exportTo(ExportFormat format) {
  Exported e{test::complexRaw(), {}, test::scratchDir() / ("path" + std::string(defaultExtension(format)))};
  ExportConfig cfg;
  cfg.home = test::testHome();
  e.mission = buildMission(e.doc, cfg);
  exportPath(e.doc, format, cfg, e.file);
  return e;
}

void expectPathCoordinates(const std::vector<Vec3>& line, const Mission& m, double alt_tol) {
  ASSERT_EQ(line.size(), m.geo.size());
  for (size_t i = 0; i < line.size(); ++i) {
    EXPECT_NEAR(line[i].x(), m.geo[i].lon, 1e-9) << "vertex " << i;
    EXPECT_NEAR(line[i].y(), m.geo[i].lat, 1e-9) << "vertex " << i;
    EXPECT_NEAR(line[i].z(), m.geo[i].alt_rel, alt_tol) << "vertex " << i;
  }
}

// The Complex path exported in `format` and read back by GDAL: ogrinfo's summary (-so) and its
// full listing, both successful.
struct ReadBack {
  Exported e;
  test::CommandResult summary, dump;
};
void readBack(ExportFormat format, ReadBack& r) {
  const std::string ogr = ogrinfo();
  ASSERT_FALSE(ogr.empty());
  r.e = exportTo(format);
  r.summary = test::runCommand(ogr + " -ro -al -so " + test::quoted(r.e.file));
  ASSERT_EQ(r.summary.exit_code, 0) << r.summary.output;
  r.dump = test::runCommand(ogr + " -ro -al " + test::quoted(r.e.file));
  ASSERT_EQ(r.dump.exit_code, 0) << r.dump.output;
}

TEST(Gdal, OpensTheGeoJson) {
  ReadBack r;
  ASSERT_NO_FATAL_FAILURE(readBack(ExportFormat::GeoJson, r));
  EXPECT_NE(r.summary.output.find("using driver `GeoJSON' successful"), std::string::npos) << r.summary.output;
  const auto counts = featureCounts(r.summary.output);
  ASSERT_EQ(counts.size(), 1u) << r.summary.output;
  EXPECT_EQ(counts.begin()->second, static_cast<int>(1 + r.e.doc.obstacles.size()));
  EXPECT_NE(r.summary.output.find("EPSG\",4326"), std::string::npos) << "GeoJSON is WGS84 (RFC 7946)";

  expectPathCoordinates(lineString(r.dump.output), r.e.mission, 1e-6);
  EXPECT_EQ(count(r.dump.output, "POINT Z ("), r.e.doc.obstacles.size());
  size_t buildings = 0;
  for (const auto& o : r.e.doc.obstacles) buildings += o.obstacle.cls == ObstacleClass::Building ? 1 : 0;
  EXPECT_EQ(count(r.dump.output, "class (String) = building"), buildings);
  EXPECT_EQ(count(r.dump.output, "threat_distance (Real) = "), r.e.doc.obstacles.size());
  EXPECT_EQ(count(r.dump.output, "confidence (Real) = "), r.e.doc.obstacles.size());
  EXPECT_NE(r.dump.output.find("id (String) = C14"), std::string::npos);
}

TEST(Gdal, OpensTheKml) {
  ReadBack r;
  ASSERT_NO_FATAL_FAILURE(readBack(ExportFormat::Kml, r));
  EXPECT_NE(r.summary.output.find("KML' successful"), std::string::npos) << r.summary.output;  // LIBKML or KML
  const auto counts = featureCounts(r.summary.output);
  ASSERT_TRUE(counts.count("Path") && counts.count("Obstacles")) << r.summary.output;
  EXPECT_EQ(counts.at("Path"), 1);
  EXPECT_EQ(counts.at("Obstacles"), static_cast<int>(r.e.doc.obstacles.size()));

  expectPathCoordinates(lineString(r.dump.output), r.e.mission, 1e-4);  // KML text: 0.1 mm
  EXPECT_EQ(count(r.dump.output, "POINT Z ("), r.e.doc.obstacles.size());
  EXPECT_EQ(count(r.dump.output, "threat_distance (String) = "), r.e.doc.obstacles.size());
  EXPECT_NE(r.dump.output.find("class (String) = tree"), std::string::npos);
}

}  // namespace
}  // namespace gapf::pipeline
