// Every model the detector cannot use gives a gapf::InputError that says what was wrong.
#include "gapf/common/input_error.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/common/atomic_file.hpp"

#include "detect_test_util.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>
#include <vector>

using namespace gapf::detect;
using gapf::detect::testing::fixture;

namespace {
std::string loadError(const std::filesystem::path& model, DetectorConfig cfg = {}) {
  try {
    Detector d(model, {}, cfg);
  } catch (const gapf::InputError& e) {
    return e.what();
  }
  return "<loaded without error>";
}
#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)
}  // namespace

TEST(ModelErrors, MissingFile) {
  const auto e = loadError("/nonexistent/model.onnx");
  EXPECT_HAS(e, "/nonexistent/model.onnx");
  EXPECT_HAS(e, "does not exist");
}

TEST(ModelErrors, EmptyFile) {
  const auto p = std::filesystem::temp_directory_path() / ("gapf-empty-" + std::to_string(::getpid()) + ".onnx");
  gapf::writeFileAtomically(p, "");
  EXPECT_HAS(loadError(p), "not an ONNX model");
  std::filesystem::remove(p);
}

TEST(ModelErrors, NamesFileDisagreesWithHead) {
  const auto p = std::filesystem::temp_directory_path() / ("gapf-names-" + std::to_string(::getpid()) + ".txt");
  gapf::writeFileAtomically(p, "a\nb\nc\n");
  DetectorConfig cfg;
  cfg.names_file = p;
  const auto e = loadError(fixture("stock_tiny_op12.onnx"), cfg);
  EXPECT_HAS(e, "3 class names");
  EXPECT_HAS(e, "the head has 2 classes");
  std::filesystem::remove(p);
}

TEST(ModelErrors, BadThresholds) {
  DetectorConfig cfg;
  cfg.iou_threshold = 0.f;
  EXPECT_THROW(Detector(fixture("stock_tiny_op12.onnx"), {}, cfg), gapf::InputError);
}

TEST(ModelErrors, InputSizeOverrides) {
  DetectorConfig cfg;
  cfg.input_size = {96, 100};
  EXPECT_HAS(loadError(fixture("stock_tiny_op12.onnx"), cfg), "override 96x100 is not a multiple of 32");
  cfg.input_size = {128, 128};
  // Its anchor count is baked in (a constant Concat): the shape check fails and says why.
  EXPECT_HAS(loadError(fixture("decoded_simple.onnx"), cfg), "exported at 64x64 and does not run at another");
}

namespace {

// Models in tests/data/detect that fail to load, and the phrases their message must hold.
struct BadModel {
  const char* name;
  const char* fixture;
  std::vector<std::string> phrases;
};
const BadModel kBadModels[] = {
    {"Directory", "", {"is a directory"}},
    {"NotOnnx", "not_onnx.onnx", {"not_onnx.onnx", "not an ONNX model"}},
    {"NotADetectionTask", "segment_task.onnx", {"'segment' model"}},
    {"WrongChannelCount",
     "wrong_shape.onnx",
     {"has shape 1x7x84", "not a YOLOv8 detection layout",
      "expected 1x6xN (decoded) or 1x66xN (raw head) for its 2 class names", "N = 84 anchors for a 64x64 input"}},
    {"WrongAnchorCount", "wrong_count.onnx", {"has shape 1x66x50", "N = 84"}},
    {"DynamicQuantisationIsNamed",
     "dynquant.onnx",
     {"OpenCV 4.6 DNN cannot run", "DynamicQuantizeLinear", "ConvInteger", "dynamically quantised"}},
    {"InputNotMultipleOf32", "input_100.onnx", {"100x100", "not a multiple of 32"}},
    {"DynamicInput", "dynamic_input.onnx", {"dynamic size 1x3xheightxwidth", "static image size"}},
    {"OperatorOpenCvRejectsIsNamedFromItsMessage",
     "unknown_op.onnx",
     {"OpenCV 4.6 DNN cannot load model", "operator Hardmax is not supported"}},
};

void PrintTo(const BadModel& m, std::ostream* os) { *os << "fixture \"" << m.fixture << "\""; }

class ModelErrorMessage : public ::testing::TestWithParam<BadModel> {};

}  // namespace

TEST_P(ModelErrorMessage, SaysWhatIsWrong) {
  const auto e = loadError(fixture(GetParam().fixture));
  for (const auto& phrase : GetParam().phrases) EXPECT_HAS(e, phrase);
}

INSTANTIATE_TEST_SUITE_P(ModelErrors, ModelErrorMessage, ::testing::ValuesIn(kBadModels),
                         [](const ::testing::TestParamInfo<BadModel>& p) { return std::string(p.param.name); });
