// Every model the detector cannot use gives a gapf::InputError that says what was wrong.
#include "gapf/common/input_error.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/detect/error.hpp"
#include "gapf/common/atomic_file.hpp"

#include "detect_test_util.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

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

TEST(ModelErrors, Directory) { EXPECT_HAS(loadError(fixture("")), "is a directory"); }

TEST(ModelErrors, NotOnnx) {
  const auto e = loadError(fixture("not_onnx.onnx"));
  EXPECT_HAS(e, "not_onnx.onnx");
  EXPECT_HAS(e, "not an ONNX model");
}

TEST(ModelErrors, EmptyFile) {
  const auto p = std::filesystem::temp_directory_path() / ("gapf-empty-" + std::to_string(::getpid()) + ".onnx");
  gapf::writeFileAtomically(p, "");
  EXPECT_HAS(loadError(p), "not an ONNX model");
  std::filesystem::remove(p);
}

TEST(ModelErrors, WrongChannelCount) {
  const auto e = loadError(fixture("wrong_shape.onnx"));
  EXPECT_HAS(e, "has shape 1x7x84");
  EXPECT_HAS(e, "not a YOLOv8 detection layout");
  EXPECT_HAS(e, "expected 1x6xN (decoded) or 1x66xN (raw head) for its 2 class names");
  EXPECT_HAS(e, "N = 84 anchors for a 64x64 input");
}

TEST(ModelErrors, WrongAnchorCount) {
  const auto e = loadError(fixture("wrong_count.onnx"));
  EXPECT_HAS(e, "has shape 1x66x50");
  EXPECT_HAS(e, "N = 84");
}

TEST(ModelErrors, DynamicQuantisationIsNamed) {
  const auto e = loadError(fixture("dynquant.onnx"));
  EXPECT_HAS(e, "OpenCV 4.6 DNN cannot run");
  EXPECT_HAS(e, "DynamicQuantizeLinear");
  EXPECT_HAS(e, "ConvInteger");
  EXPECT_HAS(e, "dynamically quantised");
}

TEST(ModelErrors, InputNotMultipleOf32) {
  const auto e = loadError(fixture("input_100.onnx"));
  EXPECT_HAS(e, "100x100");
  EXPECT_HAS(e, "not a multiple of 32");
}

TEST(ModelErrors, DynamicInput) {
  const auto e = loadError(fixture("dynamic_input.onnx"));
  EXPECT_HAS(e, "dynamic size 1x3xheightxwidth");
  EXPECT_HAS(e, "static image size");
}

TEST(ModelErrors, NotADetectionTask) {
  EXPECT_HAS(loadError(fixture("segment_task.onnx")), "'segment' model");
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

TEST(ModelErrors, OperatorOpenCvRejectsIsNamedFromItsMessage) {
  const auto e = loadError(fixture("unknown_op.onnx"));
  EXPECT_HAS(e, "OpenCV 4.6 DNN cannot load model");
  EXPECT_HAS(e, "operator Hardmax is not supported");
}
