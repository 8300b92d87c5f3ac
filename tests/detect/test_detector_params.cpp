// The detector's settings declared once (detect/src/params.cpp): the JSON reader and writer of a
// --config file's "detect" section, the Detector's range check and detect/README.md's table all
// come from the declaration.
#include "gapf/common/input_error.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/detect/json_io.hpp"
#include "gapf/detect/params.hpp"

#include "error_of.hpp"
#include "param_perturb.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>

using namespace gapf;
using namespace gapf::detect;
using nlohmann::json;

namespace {

std::string errorOf(const std::function<void()>& f) { return gapf::testing::errorOf<gapf::InputError>(f); }

DetectorConfig read(const std::string& text) {
  DetectorConfig c;
  readDetectorConfig(json::parse(text), "d.json", "detect", c);
  return c;
}

}  // namespace

// Every declared field moved off its default (tests/support/param_perturb.hpp) survives the
// writer -> reader trip: a reader that ignores a key, or a writer that drops one, fails here,
// which a trip of the defaults cannot show.
TEST(DetectorParams, WriterAndReaderCarryEveryNonDefaultValue) {
  const DetectorConfig moved = gapf::testing::perturbed(DetectorConfig{});
  const json written = detectorConfigJson(moved);
  const json defaults = detectorConfigJson(DetectorConfig{});
  ASSERT_EQ(written.size(), defaults.size());
  for (const auto& [key, value] : written.items()) {
    if (value.is_object()) {
      for (const auto& [sub, v] : value.items()) EXPECT_NE(v, defaults[key][sub]) << key << "." << sub;
    } else {
      EXPECT_NE(value, defaults[key]) << key;
    }
  }
  DetectorConfig back;
  readDetectorConfig(written, "w.json", "detect", back);
  EXPECT_EQ(detectorConfigJson(back), written);
  EXPECT_EQ(back.conf_threshold, moved.conf_threshold);  // the floats, exactly
  EXPECT_EQ(back.iou_threshold, moved.iou_threshold);
  EXPECT_EQ(back.rect_input, moved.rect_input);
  EXPECT_DOUBLE_EQ(back.tiling.overlap, moved.tiling.overlap);
  EXPECT_NE(back.conf_threshold, DetectorConfig{}.conf_threshold);
}

// A float is written as its shortest decimal (0.45f as 0.45, not 0.449999988), so the JSON, the
// table and the options' defaults show what was declared.
TEST(DetectorParams, FloatsAreWrittenAsTheirShortestDecimal) {
  EXPECT_EQ(floatAsDecimal(0.45f), 0.45);
  EXPECT_EQ(floatAsDecimal(0.25f), 0.25);
  EXPECT_EQ(floatAsDecimal(1e-7f), 1e-7);
  EXPECT_EQ(detectorConfigJson(DetectorConfig{})["iou"].dump(), "0.45");
  EXPECT_EQ(read(R"({"conf": 0.3})").conf_threshold, 0.3f);
}

TEST(DetectorParams, OutOfRangeAndUnknownKeysNameTheKey) {
  EXPECT_EQ(errorOf([] { read(R"({"conf": 1.5})"); }), "d.json: detect.conf: must be in [0, 0.999]");
  EXPECT_EQ(errorOf([] { read(R"({"iou": 0})"); }), "d.json: detect.iou: must be in [0.01, 1]");
  EXPECT_EQ(errorOf([] { read(R"({"max_detections": -1})"); }), "d.json: detect.max_detections: must be a non-negative integer");
  EXPECT_EQ(errorOf([] { read(R"({"pad_value": 256})"); }), "d.json: detect.pad_value: must be in [0, 255]");
  EXPECT_EQ(errorOf([] { read(R"({"tiling": {"overlap": 0.95}})"); }), "d.json: detect.tiling.overlap: must be in [0, 0.9]");
  EXPECT_EQ(errorOf([] { read(R"({"rect": 1})"); }), "d.json: detect.rect: must be true or false");
  EXPECT_EQ(errorOf([] { read(R"({"conf_threshold": 0.3})"); }), "d.json: detect.conf_threshold: is not a known field");
}

// The Detector checks a library caller's config with the same declaration, before the model.
TEST(DetectorParams, TheDetectorRefusesAnOutOfRangeConfigNamingTheKey) {
  DetectorConfig c;
  c.iou_threshold = 0.f;
  EXPECT_EQ(errorOf([&] { Detector("/nonexistent/model.onnx", {}, c); }), "detector: iou must be in [0.01, 1]");
  c = {};
  c.tiling.contained = 1.5;
  EXPECT_EQ(errorOf([&] { Detector("/nonexistent/model.onnx", {}, c); }), "detector: tiling.contained must be in (0, 1]");
  // An in-range config gets as far as the model.
  EXPECT_NE(errorOf([] { Detector("/nonexistent/model.onnx", {}, DetectorConfig{}); }).find("model.onnx"), std::string::npos);
}

// detect/README.md's settings table must be the generated one. On a mismatch, regenerate it with
//   GAPF_WRITE_PARAM_TABLE=1 build/tests/detect/detect_test_detector_params
TEST(DetectorParams, ReadmeTableIsTheGeneratedOne) {
  const std::string generated = detectorSettingsMarkdown();
  const std::string current =
      gapf::readmeSection((std::filesystem::path(GAPF_SOURCE_DIR) / "detect/README.md").string(),
                          "<!-- detector-settings:begin -->\n", "<!-- detector-settings:end -->", generated);
  EXPECT_EQ(current, generated) << "detect/README.md's settings table is stale; regenerate it with\n"
                                   "  GAPF_WRITE_PARAM_TABLE=1 build/tests/detect/detect_test_detector_params";
}
