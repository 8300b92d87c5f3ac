// The mapping config's JSON form: defaults, every section, errors naming the key.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/config.hpp"
#include "gapf/mapping/params.hpp"
#include "gapf/mapping/uncertainty.hpp"

#include "error_of.hpp"
#include "param_perturb.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <optional>
#include <utility>
#include <vector>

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
  EXPECT_NE(e.find("m.json: lift.max_rnage_m: is not a known field"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"fusion": {"min_observations": 0}})", "m.json"); });
  EXPECT_NE(e.find("m.json: fusion.min_observations: must be >= 1"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"fusion": {"min_observations": 1.5}})", "m.json"); });
  EXPECT_NE(e.find("fusion.min_observations: must be a non-negative integer"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"lift": {"default_height_m": {"car": 2}}})", "m.json"); });
  EXPECT_NE(e.find("lift.default_height_m.car: is not a class"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"attitude": {"pitch_deg": -120}})", "m.json"); });
  EXPECT_NE(e.find("attitude.pitch_deg: must be in [-90, 90]"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"lift": {"refine": 1}})", "m.json"); });
  EXPECT_NE(e.find("lift.refine: must be true or false"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"octomap": 3})", "m.json"); });
  EXPECT_NE(e.find("m.json: octomap: must be an object"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"({"liftt": {}})", "m.json"); });
  EXPECT_NE(e.find("m.json: liftt: is not a known field"), std::string::npos) << e;
  e = errorOf([] { parseMappingConfig(R"([1, 2])", "m.json"); });
  EXPECT_NE(e.find("m.json: expected a JSON object"), std::string::npos) << e;
  e = errorOf([] { loadMappingConfig("/nonexistent/mapping.json"); });
  EXPECT_NE(e.find("/nonexistent/mapping.json"), std::string::npos) << e;
}

// Every out-of-range value the declarations cover is an InputError naming its key, in the file
// and at the constructors (both read the one declaration of params.cpp).
TEST(MappingConfig, OutOfRangeValuesNameTheirKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"fusion": {"outlier_mads": -5}})", "fusion.outlier_mads: must be > 0"},
      {R"({"fusion": {"outlier_floor_m": -1}})", "fusion.outlier_floor_m: must be >= 0"},
      {R"({"fusion": {"range_scale_m": -2}})", "fusion.range_scale_m: must be >= 0 (0: off)"},
      {R"({"fusion": {"tau_floor": 0}})", "fusion.tau_floor: must be in (0, 1]"},
      {R"({"fusion": {"eta": {"pole": 0}}})", "fusion.eta.pole: must be > 0"},
      {R"({"fusion": {"top_above_m": {"tree": -1}}})", "fusion.top_above_m.tree: must be >= 0"},
      {R"({"fusion": {"parallax": {"min_views": 1}}})", "fusion.parallax.min_views: must be >= 2"},
      {R"({"fusion": {"parallax": {"max_off_nadir_deg": 120}}})", "fusion.parallax.max_off_nadir_deg: must be in [0, 90]"},
      {R"({"lift": {"tree_clear_height_m": -3}})", "lift.tree_clear_height_m: must be >= 0"},
      {R"({"lift": {"tree_clear_height_weight": -1}})", "lift.tree_clear_height_weight: must be >= 0"},
      {R"({"lift": {"tree_max_clear_height_m": -1}})", "lift.tree_max_clear_height_m: must be >= 0"},
      {R"({"lift": {"min_top_ray_angle_deg": 95}})", "lift.min_top_ray_angle_deg: must be in [0, 90]"},
      {R"({"lift": {"min_ray_depression": 2}})", "lift.min_ray_depression: must be in [0, 1]"},
      {R"({"lift": {"min_uncut_edges": 5}})", "lift.min_uncut_edges: must be in [0, 4]"},
      {R"({"lift": {"tree_canopy_aspect": 0}})", "lift.tree_canopy_aspect: must be in (0, 2]"},
      {R"({"lift": {"default_height_m": {"building": -4}}})", "lift.default_height_m.building: must be > 0"},
      {R"({"attitude": {"heading_deg": 400}})", "attitude.heading_deg: must be in [-360, 360]"},
      {R"({"attitude": {"roll_deg": -200}})", "attitude.roll_deg: must be in [-180, 180]"},
      {R"({"srt": {"altitude_m": -1}})", "srt.altitude_m: must be >= 0"},
      {R"({"resolve": {"track_min_displacement_m": 0}})", "resolve.track_min_displacement_m: must be > 0"},
      {R"({"octomap": {"resolution_m": 0.001}})", "octomap.resolution_m: must be in [0.01, 10]"},
  };
  for (const auto& c : cases) {
    const std::string& text = c.first;  // a named reference: clang 14 cannot capture a structured binding
    const std::string e = errorOf([&] { parseMappingConfig(text, "m.json"); });
    EXPECT_EQ(e, "m.json: " + c.second) << text;
  }
  FusionConfig f;
  f.outlier_mads = -5;
  EXPECT_EQ(errorOf([&] { ObstacleFuser{f}; }), "fusion: outlier_mads must be > 0");
  LiftConfig l;
  l.tree_clear_height_m = -3;
  EXPECT_EQ(errorOf([&] { Lifter(gapf::CameraIntrinsics::fromHorizontalFov(640, 480, 80.0), l); }),
            "lift: tree_clear_height_m must be >= 0");
  InflationConfig i;
  i.k_sigma = -1;
  EXPECT_EQ(errorOf([&] { inflateForPlanning({}, i, {}, 0.3); }), "inflation: k_sigma must be in [0, 100]");
  EXPECT_NO_THROW(validate(MappingConfig{}));  // every default is in its own range
}

// What the writer writes the reader reads back, with every field changed from its default (a
// reader that ignored a key, or a writer that dropped one, fails here).
TEST(MappingConfig, WriterAndReaderAgreeOnChangedValues) {
  MappingConfig c;
  c.lift.ground_z = 1.25;
  c.lift.tree_clear_height_m = 3.5;
  c.lift.default_height_m = {9, 7, 2.5, 12};
  c.lift.refine = false;
  c.lift.refine_iterations = 12;
  c.fusion.outlier_mads = 4.5;
  c.fusion.id_prefix = "x";
  c.fusion.threat.eta = {2, 1.5, 1.4, 1.1};
  c.fusion.uncertainty.pose.gps_sigma_m = 0.25;
  c.fusion.uncertainty.top_below_m = {0.5, 0.5, 0.5, 0.5};
  c.fusion.parallax.min_views = 3;
  c.attitude.pitch_deg = -45;
  c.srt.altitude_m = 42.0;
  c.srt.skip_bad_blocks = false;
  c.resolve.track_min_displacement_m = 2.5;
  c.octomap_resolution_m = 0.4;
  const nlohmann::json written = gapf::writeParams(c);
  const MappingConfig back = parseMappingConfig(written.dump(), "w.json");
  EXPECT_EQ(gapf::writeParams(back), written);
  EXPECT_DOUBLE_EQ(back.lift.tree_clear_height_m, 3.5);
  EXPECT_DOUBLE_EQ(back.fusion.outlier_mads, 4.5);
  EXPECT_EQ(back.fusion.parallax.min_views, 3);
  EXPECT_EQ(back.srt.altitude_m, std::optional<double>(42.0));
  EXPECT_DOUBLE_EQ(back.srt.defaults.pitch_deg, -45);  // the attitude reaches the SRT reader
  EXPECT_DOUBLE_EQ(back.octomap_resolution_m, 0.4);

  // Every declared field moved off its default (tests/support/param_perturb.hpp) survives the trip.
  const nlohmann::json all = gapf::writeParams(gapf::testing::perturbed(MappingConfig{}));
  const nlohmann::json defaults = gapf::writeParams(MappingConfig{});
  for (const auto& [section, fields] : all.items())
    for (const auto& [key, value] : fields.items()) EXPECT_NE(value, defaults[section][key]) << section << "." << key;
  EXPECT_EQ(gapf::writeParams(parseMappingConfig(all.dump(), "all.json")), all);
}

// mapping/README.md's settings table must be the generated one. On a mismatch, regenerate it with
//   GAPF_WRITE_PARAM_TABLE=1 build/tests/mapping/mapping_test_config
TEST(MappingConfig, ReadmeTableIsTheGeneratedOne) {
  const std::string generated = mappingSettingsMarkdown();
  const std::string current = gapf::readmeSection(std::string(GAPF_SOURCE_DIR) + "/mapping/README.md",
                                                  "<!-- settings:begin -->\n", "<!-- settings:end -->", generated);
  EXPECT_EQ(current, generated) << "mapping/README.md's settings table is stale; regenerate it with\n"
                                   "  GAPF_WRITE_PARAM_TABLE=1 build/tests/mapping/mapping_test_config";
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
