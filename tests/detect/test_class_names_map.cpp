// Class names (ONNX metadata literal, names files) and class maps (Eq. 6).
#include "gapf/common/input_error.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/detect/class_names.hpp"
#include "gapf/detect/json_io.hpp"
#include "error_of.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <functional>

using namespace gapf::detect;
using gapf::ObstacleClass;
namespace fs = std::filesystem;

namespace {
// The message of the InputError that f throws ("" for none).
std::string errorOf(const std::function<void()>& f) { return gapf::testing::errorOf<gapf::InputError>(f); }
fs::path tempFile(const std::string& name, const std::string& contents) {
  const fs::path p = fs::temp_directory_path() / ("gapf-detect-test-" + std::to_string(::getpid()) + "-" + name);
  gapf::writeFileAtomically(p, contents);
  return p;
}
}  // namespace

TEST(NamesLiteral, PythonDictRepr) {
  EXPECT_EQ(parseNamesLiteral("{0: 'tree', 1: 'pole', 2: 'sign', 3: 'building'}", "t"),
            (std::vector<std::string>{"tree", "pole", "sign", "building"}));
  // Python switches to double quotes when the string holds a single quote; escapes; unicode.
  EXPECT_EQ(parseNamesLiteral(R"({0: "men's room", 1: 'a\'b', 2: 'back\\slash', 3: 'caf\xe9'})", "t"),
            (std::vector<std::string>{"men's room", "a'b", "back\\slash", "caf\xc3\xa9"}));
  EXPECT_EQ(parseNamesLiteral("{\n 1 : 'b' ,0:'a',}", "t"), (std::vector<std::string>{"a", "b"}));
  // Keys out of order / missing ids.
  EXPECT_EQ(parseNamesLiteral("{2: 'c', 0: 'a'}", "t"), (std::vector<std::string>{"a", "class1", "c"}));
  // JSON object and list forms.
  EXPECT_EQ(parseNamesLiteral(R"({"0": "a", "1": "b"})", "t"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(parseNamesLiteral("['x', \"y\"]", "t"), (std::vector<std::string>{"x", "y"}));
}

TEST(NamesLiteral, MalformedInputNamesSourceAndPosition) {
  const auto e1 = errorOf([] { parseNamesLiteral("{0: 'tree', 1: pole}", "m.onnx metadata 'names'"); });
  EXPECT_NE(e1.find("m.onnx metadata 'names'"), std::string::npos) << e1;
  EXPECT_NE(e1.find("character 15"), std::string::npos) << e1;
  EXPECT_NE(errorOf([] { parseNamesLiteral("{0: 'a'", "s"); }).find("expected '}'"), std::string::npos);
  EXPECT_NE(errorOf([] { parseNamesLiteral("{0: 'a', 0: 'b'}", "s"); }).find("duplicate class id 0"),
            std::string::npos);
  EXPECT_NE(errorOf([] { parseNamesLiteral("{}", "s"); }).find("no class names"), std::string::npos);
  EXPECT_NE(errorOf([] { parseNamesLiteral("{0: 'a'} trailing", "s"); }).find("after the literal"),
            std::string::npos);
  EXPECT_NE(errorOf([] { parseNamesLiteral("{-1: 'a'}", "s"); }).find("class id"), std::string::npos);
}

TEST(NamesFile, OneNamePerLine) {
  const auto p = tempFile("names.txt", "tree\n  pole \r\nsign\n\n\n");
  EXPECT_EQ(readNamesFile(p), (std::vector<std::string>{"tree", "pole", "sign"}));
  const auto bad = tempFile("bad-names.txt", "tree\n\npole\n");
  const auto e = errorOf([&] { readNamesFile(bad); });
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  EXPECT_NE(errorOf([] { readNamesFile("/nonexistent/names.txt"); }).find("/nonexistent/names.txt"),
            std::string::npos);
  fs::remove(p);
  fs::remove(bad);
}

TEST(ClassMap, DefaultMapsByName) {
  ClassMap m;
  EXPECT_TRUE(m.isByName());
  EXPECT_EQ(m.map("tree"), ObstacleClass::Tree);
  EXPECT_EQ(m.map(" Building "), ObstacleClass::Building);
  EXPECT_FALSE(m.map("car").has_value());
  EXPECT_EQ(m.unlisted({"tree", "car", "pole"}), (std::vector<std::string>{"car"}));
}

TEST(ClassMap, JsonMapAndNormalisedLookup) {
  const ClassMap m = parseClassMapJson(
      R"({"format": "gapf.class-map/1", "classes": {"Stop_Sign": "sign", "potted plant": "discard",
          "utility-pole": "Pole"}})",
      "inline");
  EXPECT_EQ(m.map("stop sign"), ObstacleClass::Sign);
  EXPECT_EQ(m.map("STOP-SIGN"), ObstacleClass::Sign);
  EXPECT_EQ(m.map("utility  pole"), ObstacleClass::Pole);
  EXPECT_FALSE(m.map("potted plant").has_value());
  EXPECT_TRUE(m.listed("potted plant"));
  EXPECT_FALSE(m.map("tree").has_value());  // not listed -> discarded (a file map is not by-name)
  EXPECT_FALSE(m.listed("tree"));
  EXPECT_EQ(ClassMap::normalise("  Traffic__Light- "), "traffic light");
}

TEST(ClassMap, BadFilesGiveClearErrors) {
  auto e = [](const char* text) { return errorOf([&] { parseClassMapJson(text, "m.json"); }); };
  EXPECT_NE(e(R"({"classes": {"car": "vehicle"}})").find("classes.\"car\" is \"vehicle\""), std::string::npos);
  EXPECT_NE(e(R"({"classes": {"car": 3}})").find("must be a string"), std::string::npos);
  EXPECT_NE(e(R"({"clases": {}})").find("unknown key \"clases\""), std::string::npos);
  EXPECT_NE(e(R"({"model": "x"})").find("missing object \"classes\""), std::string::npos);
  EXPECT_NE(e(R"({"classes": {"Stop sign": "sign", "stop_sign": "pole"}})").find("listed twice"),
            std::string::npos);
  EXPECT_NE(e(R"({"classes": {"a": "tree",}})").find("invalid JSON"), std::string::npos);
  EXPECT_NE(e(R"({"format": "other/2", "classes": {}})").find("not \"gapf.class-map/1\""), std::string::npos);
  EXPECT_NE(e("[1, 2]").find("m.json"), std::string::npos);
  const auto missing = errorOf([] { loadClassMap("/nonexistent/map.json"); });
  EXPECT_NE(missing.find("/nonexistent/map.json"), std::string::npos) << missing;
}

TEST(ClassMap, ShippedMapsLoad) {
  const fs::path dir = fs::path(GAPF_SOURCE_DIR) / "detect" / "class-maps";
  const ClassMap coco = loadClassMap(dir / "coco80.json");
  const std::vector<std::string> coco_names{"person", "traffic light", "fire hydrant", "stop sign", "parking meter",
                                            "potted plant", "car", "toothbrush"};
  EXPECT_TRUE(coco.unlisted(coco_names).empty());
  EXPECT_EQ(coco.map("stop sign"), ObstacleClass::Sign);
  EXPECT_EQ(coco.map("traffic light"), ObstacleClass::Sign);
  EXPECT_EQ(coco.map("parking meter"), ObstacleClass::Pole);
  EXPECT_FALSE(coco.map("potted plant").has_value());
  EXPECT_FALSE(coco.map("person").has_value());
  const ClassMap bundled = loadClassMap(dir / "gapf-yolov8n.json");
  for (auto c : gapf::kAllObstacleClasses) EXPECT_EQ(bundled.map(gapf::toString(c)), c);
  const ClassMap vis = loadClassMap(dir / "visdrone-template.json");
  EXPECT_FALSE(vis.map("pedestrian").has_value());
  EXPECT_TRUE(vis.listed("awning-tricycle"));
  EXPECT_EQ(vis.map("traffic sign"), ObstacleClass::Sign);
}
