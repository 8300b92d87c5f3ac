// The mapping config's JSON form: defaults, every section, errors naming the key.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/config.hpp"

#include "error_of.hpp"

#include <gtest/gtest.h>

#include <functional>

using namespace gapf;
using namespace gapf::mapping;

std::string errorOf(const std::function<void()>& f) { return gapf::testing::errorOf<gapf::InputError>(f); }

TEST(MappingConfig, EmptyObjectGivesTheDefaults) {
  const auto c = parseMappingConfig("{}", "m.json");
  EXPECT_DOUBLE_EQ(c.lift.ground_z, LiftConfig{}.ground_z);
  EXPECT_DOUBLE_EQ(c.lift.max_range_m, LiftConfig{}.max_range_m);
  EXPECT_EQ(c.fusion.min_observations, 1);
  EXPECT_DOUBLE_EQ(c.attitude.pitch_deg, -90.0);
  EXPECT_TRUE(c.resolve.heading_from_track);
}

TEST(MappingConfig, EverySectionIsRead) {
  const auto c = parseMappingConfig(R"({
    "lift": {"ground_z": 1.5, "max_range_m": 80, "refine": false, "default_height_m": {"tree": 12, "Building": 20}},
    "fusion": {"gate_base_m": 3, "min_observations": 2, "confidence_top_k": 5, "id_prefix": "obs", "rho0": 2},
    "attitude": {"heading_deg": 45, "pitch_deg": -60},
    "srt": {"allow_truncated_last_block": true},
    "resolve": {"heading_from_track": false},
    "octomap": {"resolution_m": 0.5}})", "m.json");
  EXPECT_DOUBLE_EQ(c.lift.ground_z, 1.5);
  EXPECT_DOUBLE_EQ(c.lift.max_range_m, 80);
  EXPECT_FALSE(c.lift.refine);
  EXPECT_DOUBLE_EQ(c.lift.default_height_m[0], 12);
  EXPECT_DOUBLE_EQ(c.lift.default_height_m[3], 20);
  EXPECT_DOUBLE_EQ(c.lift.default_height_m[1], LiftConfig{}.default_height_m[1]);
  EXPECT_DOUBLE_EQ(c.fusion.gate_base_m, 3);
  EXPECT_EQ(c.fusion.min_observations, 2);
  EXPECT_EQ(c.fusion.confidence_top_k, 5);
  EXPECT_EQ(c.fusion.id_prefix, "obs");
  EXPECT_DOUBLE_EQ(c.fusion.threat.rho0, 2);
  EXPECT_DOUBLE_EQ(c.srt.defaults.pitch_deg, -60);  // attitude defaults reach the SRT reader
  EXPECT_DOUBLE_EQ(c.resolve.default_heading_deg, 45);
  EXPECT_TRUE(c.srt.allow_truncated_last_block);
  EXPECT_FALSE(c.resolve.heading_from_track);
  EXPECT_DOUBLE_EQ(c.octomap_resolution_m, 0.5);
}

TEST(MappingConfig, ErrorsNameTheKey) {
  auto e = errorOf([] { parseMappingConfig(R"({"lift": {"max_rnage_m": 3}})", "m.json"); });
  EXPECT_NE(e.find("m.json: lift: unknown key \"max_rnage_m\""), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"fusion": {"min_observations": 0}})", "m.json"); });
  EXPECT_NE(e.find("fusion.min_observations"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"fusion": {"min_observations": 1.5}})", "m.json"); });
  EXPECT_NE(e.find("\"min_observations\" must be an integer"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"lift": {"default_height_m": {"car": 2}}})", "m.json"); });
  EXPECT_NE(e.find("unknown class \"car\""), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"attitude": {"pitch_deg": -120}})", "m.json"); });
  EXPECT_NE(e.find("attitude.pitch_deg"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"lift": {"refine": 1}})", "m.json"); });
  EXPECT_NE(e.find("\"refine\" must be true or false"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"([1, 2])", "m.json"); });
  EXPECT_NE(e.find("m.json: expected a JSON object"), std::string::npos) << e;
  e = errorOf([] { loadMappingConfig("/nonexistent/mapping.json"); });
  EXPECT_NE(e.find("/nonexistent/mapping.json"), std::string::npos) << e;
}

#include "gapf/mapping/json_adapter.hpp"

TEST(MappingJson, FusedObstaclesCarryObservationsAndWgs84) {
  ObstacleFuser fuser;
  LiftedObservation o;
  o.cls = ObstacleClass::Pole;
  o.confidence = 0.8;
  o.foot_W = Vec3(10, 20, 0);
  o.radius = 0.3;
  o.height = 9;
  o.height_measured = true;
  o.frame_index = 4;
  fuser.addFrame({o});
  o.frame_index = 5;
  fuser.addFrame({o});
  const auto fused = fuser.obstacles();
  const GeoFrame geo(47.0, 8.0);
  const auto j = fusedObstaclesJson(fused, geo);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["id"], "m0001");
  EXPECT_EQ(j[0]["class"], "pole");
  EXPECT_EQ(j[0]["shape"], "column");
  EXPECT_EQ(j[0]["observations"], 2);
  EXPECT_EQ(j[0]["first_frame"], 4);
  EXPECT_EQ(j[0]["last_frame"], 5);
  EXPECT_NEAR(j[0]["threat_distance"].get<double>(), 1.3 / 0.8, 1e-12);  // Eq. 7, pole eta 1.3
  EXPECT_NEAR(j[0]["wgs84"]["lat"].get<double>(), 47.0 + 20.0 / 111200.0, 2e-6);
  EXPECT_FALSE(fusedObstacleJson(fused[0]).contains("wgs84"));
}
