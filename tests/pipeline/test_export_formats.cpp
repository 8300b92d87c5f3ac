// QGroundControl .plan (structure from QGC's "Plan File Format" developer docs), QGC WPL 110
// (MAVLink's mission plain-text format), CSV, the home point and the geodesy behind them.
#include "gapf/common/input_error.hpp"
#include "export_test_util.hpp"

#include "gapf/common/atomic_file.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace gapf::pipeline {
namespace {

using nlohmann::json;

// ENU -> WGS84 without LocalCartesian: ECEF of the home point plus the ENU vector rotated by the
// textbook ENU basis at (lat0, lon0), then back to geodetic with Geocentric.
GeoWaypoint independentForward(const GeoPoint& home, const Vec3& p_W) {
  const GeographicLib::Geocentric& earth = GeographicLib::Geocentric::WGS84();
  double X0, Y0, Z0;
  earth.Forward(home.lat, home.lon, home.alt, X0, Y0, Z0);
  const double phi = home.lat * std::numbers::pi / 180.0, lam = home.lon * std::numbers::pi / 180.0;
  const Vec3 e(-std::sin(lam), std::cos(lam), 0.0);
  const Vec3 n(-std::sin(phi) * std::cos(lam), -std::sin(phi) * std::sin(lam), std::cos(phi));
  const Vec3 u(std::cos(phi) * std::cos(lam), std::cos(phi) * std::sin(lam), std::sin(phi));
  const Vec3 X = Vec3(X0, Y0, Z0) + p_W.x() * e + p_W.y() * n + p_W.z() * u;
  GeoWaypoint g;
  double h;
  earth.Reverse(X.x(), X.y(), X.z(), g.lat, g.lon, h);
  g.alt_rel = h - home.alt;
  return g;
}

ExportConfig withHome() {
  ExportConfig cfg;
  cfg.home = test::testHome();
  return cfg;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

TEST(Geodesy, LocalCartesianMatchesAnIndependentConversion) {
  const GeoPoint home = test::testHome();
  const EnuToWgs84 toGeo(home);
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(30, 25, 15), Vec3(-500, 1200, 80), Vec3(2000, -3000, 120)}) {
    const GeoWaypoint a = toGeo(p), b = independentForward(home, p);
    EXPECT_NEAR(a.lat, b.lat, 1e-10) << p.transpose();
    EXPECT_NEAR(a.lon, b.lon, 1e-10) << p.transpose();
    EXPECT_NEAR(a.alt_rel, b.alt_rel, 1e-5) << p.transpose();
  }
  // 1 km north is 1/111 degree of latitude or so; 1 km east shrinks with cos(lat).
  EXPECT_NEAR(toGeo(Vec3(0, 1000, 0)).lat - home.lat, 1000.0 / 111200.0, 2e-4);
  EXPECT_NEAR((toGeo(Vec3(1000, 0, 0)).lon - home.lon) * std::cos(home.lat * std::numbers::pi / 180), 1000.0 / 111320.0,
              2e-4);
}

TEST(QgcPlan, HasEverySectionQGroundControlWrites) {
  const PathDocument doc = test::complexRaw();
  const ExportConfig cfg = withHome();
  const Mission mission = buildMission(doc, cfg);
  const json plan = json::parse(renderQgcPlan(mission, cfg));

  ASSERT_TRUE(plan.is_object());
  EXPECT_EQ(plan.at("fileType"), "Plan");
  EXPECT_EQ(plan.at("version"), 1);
  EXPECT_EQ(plan.at("groundStation"), "QGroundControl");
  const json& fence = plan.at("geoFence");
  EXPECT_TRUE(fence.at("circles").is_array() && fence.at("circles").empty());
  EXPECT_TRUE(fence.at("polygons").is_array() && fence.at("polygons").empty());
  EXPECT_EQ(fence.at("version"), 2);
  const json& rally = plan.at("rallyPoints");
  EXPECT_TRUE(rally.at("points").is_array() && rally.at("points").empty());
  EXPECT_EQ(rally.at("version"), 2);

  const json& m = plan.at("mission");
  EXPECT_EQ(m.at("version"), 2);
  EXPECT_EQ(m.at("firmwareType"), 12);  // MAV_AUTOPILOT_PX4
  EXPECT_EQ(m.at("vehicleType"), 2);    // MAV_TYPE_QUADROTOR
  EXPECT_EQ(m.at("globalPlanAltitudeMode"), 1);
  EXPECT_TRUE(m.at("cruiseSpeed").is_number() && m.at("cruiseSpeed").get<double>() > 0);
  EXPECT_TRUE(m.at("hoverSpeed").is_number() && m.at("hoverSpeed").get<double>() > 0);
  const json& home = m.at("plannedHomePosition");
  ASSERT_TRUE(home.is_array());
  ASSERT_EQ(home.size(), 3u);
  EXPECT_DOUBLE_EQ(home[0].get<double>(), cfg.home->lat);
  EXPECT_DOUBLE_EQ(home[1].get<double>(), cfg.home->lon);
  EXPECT_DOUBLE_EQ(home[2].get<double>(), cfg.home->alt);

  const json& items = m.at("items");
  ASSERT_TRUE(items.is_array());
  ASSERT_GE(items.size(), 2u);  // a plan must contain at least one mission item
  EXPECT_EQ(items.size(), mission.waypoints.size());
  EXPECT_LT(items.size(), doc.waypoints.size());  // thinned
  for (size_t i = 0; i < items.size(); ++i) {
    const json& it = items[i];
    SCOPED_TRACE("item " + std::to_string(i));
    EXPECT_EQ(it.at("type"), "SimpleItem");
    EXPECT_EQ(it.at("command"), 16);  // MAV_CMD_NAV_WAYPOINT
    EXPECT_EQ(it.at("frame"), 3);     // MAV_FRAME_GLOBAL_RELATIVE_ALT
    EXPECT_EQ(it.at("autoContinue"), true);
    EXPECT_EQ(it.at("doJumpId"), i + 1);
    EXPECT_TRUE(it.at("AMSLAltAboveTerrain").is_null());
    EXPECT_EQ(it.at("AltitudeMode"), 1);
    const json& p = it.at("params");
    ASSERT_EQ(p.size(), 7u);
    EXPECT_EQ(p[0], 0);
    EXPECT_TRUE(p[3].is_null());  // yaw: NaN, the firmware's heading behaviour
    const GeoWaypoint want = independentForward(*cfg.home, mission.waypoints[i].p_W);
    EXPECT_NEAR(p[4].get<double>(), want.lat, 1e-10);
    EXPECT_NEAR(p[5].get<double>(), want.lon, 1e-10);
    EXPECT_NEAR(p[6].get<double>(), want.alt_rel, 1e-5);
    EXPECT_DOUBLE_EQ(it.at("Altitude").get<double>(), p[6].get<double>());
  }
  // The path starts at the ENU origin, i.e. the home point, and ends at the goal.
  EXPECT_NEAR(items.front().at("params")[4].get<double>(), cfg.home->lat, 1e-12);
  const GeoWaypoint goal = independentForward(*cfg.home, *doc.goal_W);
  EXPECT_NEAR(items.back().at("params")[4].get<double>(), goal.lat, 1e-10);
  EXPECT_NEAR(items.back().at("params")[5].get<double>(), goal.lon, 1e-10);
  EXPECT_NEAR(items.back().at("params")[6].get<double>(), doc.goal_W->z(), 1e-3);
}

TEST(QgcPlan, FirmwareAndSpeedsAreOptions) {
  ExportConfig cfg = withHome();
  cfg.firmware = Firmware::ArduPilot;
  cfg.hover_speed = 3.5;
  cfg.thin = false;
  const PathDocument doc = test::complexFinal();
  const json plan = json::parse(renderQgcPlan(buildMission(doc, cfg), cfg));
  EXPECT_EQ(plan.at("mission").at("firmwareType"), 3);
  EXPECT_DOUBLE_EQ(plan.at("mission").at("hoverSpeed").get<double>(), 3.5);
  EXPECT_EQ(plan.at("mission").at("items").size(), doc.waypoints.size());
}

TEST(QgcWpl, ParsesLineByLine) {
  const PathDocument doc = test::complexRaw();
  const ExportConfig cfg = withHome();
  const Mission mission = buildMission(doc, cfg);
  const std::string text = renderQgcWpl(mission);
  std::istringstream in(text);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "QGC WPL 110");
  size_t index = 0;
  while (std::getline(in, line)) {
    SCOPED_TRACE("line " + std::to_string(index + 2) + ": " + line);
    const std::vector<std::string> f = split(line, '\t');
    ASSERT_EQ(f.size(), 12u);
    std::vector<double> v;
    for (const std::string& s : f) {
      size_t used = 0;
      v.push_back(std::stod(s, &used));
      EXPECT_EQ(used, s.size()) << "'" << s << "' is not a plain number";
    }
    EXPECT_EQ(v[0], static_cast<double>(index));
    EXPECT_EQ(v[1], index == 0 ? 1.0 : 0.0);   // current
    EXPECT_EQ(v[2], index == 0 ? 0.0 : 3.0);   // frame: home absolute, waypoints relative
    EXPECT_EQ(v[3], 16.0);                      // NAV_WAYPOINT
    EXPECT_EQ(v[11], 1.0);                      // autocontinue
    if (index == 0) {
      EXPECT_NEAR(v[8], cfg.home->lat, 1e-9);
      EXPECT_NEAR(v[9], cfg.home->lon, 1e-9);
      EXPECT_NEAR(v[10], cfg.home->alt, 1e-4);
    } else {
      const GeoWaypoint want = independentForward(*cfg.home, mission.waypoints[index - 1].p_W);
      EXPECT_NEAR(v[8], want.lat, 1e-9);
      EXPECT_NEAR(v[9], want.lon, 1e-9);
      EXPECT_NEAR(v[10], want.alt_rel, 1e-4);
    }
    ++index;
  }
  EXPECT_EQ(index, mission.waypoints.size() + 1);
  EXPECT_EQ(text.back(), '\n');
}

TEST(Csv, HasOneRowPerWaypointWithBothFrames) {
  const PathDocument doc = test::complexRaw();
  ExportConfig cfg = withHome();
  cfg.thin = false;
  const Mission mission = buildMission(doc, cfg);
  std::istringstream in(renderCsv(mission));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "index,stage,e,n,u,lat,lon,alt_rel");
  size_t i = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split(line, ',');
    ASSERT_EQ(f.size(), 8u) << line;
    EXPECT_EQ(std::stoul(f[0]), i);
    EXPECT_EQ(f[1], doc.waypoints[i].stage);
    EXPECT_NEAR(std::stod(f[2]), doc.waypoints[i].p_W.x(), 1e-4);
    EXPECT_NEAR(std::stod(f[3]), doc.waypoints[i].p_W.y(), 1e-4);
    EXPECT_NEAR(std::stod(f[4]), doc.waypoints[i].p_W.z(), 1e-4);
    const GeoWaypoint want = independentForward(*cfg.home, doc.waypoints[i].p_W);
    EXPECT_NEAR(std::stod(f[5]), want.lat, 1e-9);
    EXPECT_NEAR(std::stod(f[6]), want.lon, 1e-9);
    EXPECT_NEAR(std::stod(f[7]), want.alt_rel, 1e-4);
    ++i;
  }
  EXPECT_EQ(i, doc.waypoints.size());
}

TEST(Home, ComesFromTheDocumentWhenPresent) {
  json j = test::complexRaw().json;
  j["home"] = {{"lat", -33.8688}, {"lon", 151.2093}, {"alt", 12.5}};
  const PathDocument doc = parsePathDocument(j, "with-home.json");
  ASSERT_TRUE(doc.home);
  const Mission m = buildMission(doc, {});
  EXPECT_DOUBLE_EQ(m.home.lat, -33.8688);
  EXPECT_NEAR(m.geo.back().lat, independentForward(*doc.home, doc.waypoints.back().p_W).lat, 1e-10);
  // A given home wins.
  const Mission given = buildMission(doc, withHome());
  EXPECT_DOUBLE_EQ(given.home.lat, test::testHome().lat);
}

TEST(Home, MissingHomeIsAClearErrorAndWritesNothing) {
  const PathDocument doc = test::complexRaw();
  ASSERT_FALSE(doc.home);
  const auto dir = test::scratchDir();
  for (ExportFormat f : {ExportFormat::Plan, ExportFormat::Wpl, ExportFormat::GeoJson, ExportFormat::Kml, ExportFormat::Csv}) {
    const auto out = dir / ("x" + std::string(defaultExtension(f)));
    try {
      exportPath(doc, f, {}, out);
      ADD_FAILURE() << "no error for " << toString(f);
    } catch (const gapf::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("no home point"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--home"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));  // no temporary left behind either
}

TEST(Home, ParsesLatLonAlt) {
  const GeoPoint g = parseGeoPoint("47.5, 8.25,+400");
  EXPECT_DOUBLE_EQ(g.lat, 47.5);
  EXPECT_DOUBLE_EQ(g.lon, 8.25);
  EXPECT_DOUBLE_EQ(g.alt, 400.0);
  for (const char* bad : {"", "47.5,8.25", "47.5,8.25,1,2", "a,b,c", "91,0,0", "0,181,0", "1,2,nan", "1,,3"})
    EXPECT_THROW(parseGeoPoint(bad), gapf::InputError) << bad;
}

TEST(PathDocument, MalformedFieldsAreNamed) {
  auto message = [](const json& j) {
    try {
      parsePathDocument(j, "bad.json");
    } catch (const gapf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  json ok = test::complexRaw().json;
  EXPECT_EQ(message(ok), "(no error)");
  json j = ok;
  j["format"] = "something";
  EXPECT_NE(message(j).find("bad.json: format"), std::string::npos);
  j = ok;
  j.erase("waypoints");
  EXPECT_NE(message(j).find("waypoints: is missing"), std::string::npos);
  j = ok;
  j["waypoints"][3]["enu"] = {1, 2};
  EXPECT_NE(message(j).find("waypoints[3].enu"), std::string::npos) << message(j);
  j = ok;
  j["obstacles"][2]["class"] = "cloud";
  EXPECT_NE(message(j).find("obstacles[2].class"), std::string::npos) << message(j);
  j = ok;
  j["home"] = {{"lat", 95.0}, {"lon", 0.0}};
  EXPECT_NE(message(j).find("home.lat"), std::string::npos) << message(j);
  j = ok;
  j["tree"][5]["parent"] = 100000;
  EXPECT_NE(message(j).find("tree[5].parent"), std::string::npos) << message(j);
}

TEST(ExportFormats, WritesEachNamedFormatOrNothing) {
  const auto dir = test::scratchDir();
  const PathDocument doc = test::complexFinal();
  EXPECT_THROW(exportFormats(doc, {"plan", "shp"}, withHome(), dir), gapf::InputError);
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "a bad name must stop the export before any file";
  const auto written = exportFormats(doc, {"plan", "kml", "csv"}, withHome(), dir, "seq1");
  ASSERT_EQ(written.size(), 3u);
  for (const char* f : {"seq1.plan", "seq1.kml", "seq1.csv"}) EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  EXPECT_EQ(written[0].format, ExportFormat::Plan);
}

TEST(Cli, ExportWritesEveryFormatAndFailsCleanly) {
  const std::filesystem::path gapf = std::filesystem::path(GAPF_BINARY_DIR) / "pipeline" / "gapf";
  ASSERT_TRUE(std::filesystem::exists(gapf)) << gapf << " not built";
  const auto dir = test::scratchDir();
  const auto fixture = test::pipelineData("paper-complex-raw.json");

  const auto out = dir / "no-home.plan";
  test::CommandResult r = test::runCommand(test::quoted(gapf) + " export --path " + test::quoted(fixture) +
                                           " --format plan --out " + test::quoted(out));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no home point"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));

  r = test::runCommand(test::quoted(gapf) + " export --path " + test::quoted(fixture) + " --format plan --home 47,8 --out " +
                       test::quoted(out));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--home"), std::string::npos) << r.output;

  r = test::runCommand(test::quoted(gapf) + " export --path " + test::quoted(fixture) + " --format kmz --home 47,8,400");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--format"), std::string::npos) << r.output;

  for (const char* f : {"plan", "wpl", "geojson", "kml", "csv", "html"}) {
    const auto file = dir / (std::string("path.") + f);
    r = test::runCommand(test::quoted(gapf) + " export --path " + test::quoted(fixture) + " --format " + f +
                         " --home 47.397742,8.545594,488 --tolerance 0.25 --out " + test::quoted(file));
    EXPECT_EQ(r.exit_code, 0) << f << ": " << r.output;
    EXPECT_TRUE(std::filesystem::exists(file)) << f;
  }
  const json plan = json::parse(readFile(dir / "path.plan"));
  EXPECT_EQ(plan.at("fileType"), "Plan");
}

}  // namespace
}  // namespace gapf::pipeline
