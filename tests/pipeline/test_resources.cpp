// The default model's resolution (gapf/pipeline/resources.hpp): --model wins, then the source
// checkout's models/, then the installed prefix beside the executable, then the configured data
// folder. tools/setup/check-install.sh and check-deb.sh run the installed executable itself.
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/resources.hpp"
#include "gapf_cli.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <cstdlib>
#include <fstream>

#include <unistd.h>

namespace fs = std::filesystem;
using gapf::pipeline::defaultModelCandidates;
using gapf::pipeline::resolveModel;

namespace {

class ResourcesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("gapf-resources-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path touch(const fs::path& rel) {
    const fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << "x";
    return p;
  }
  fs::path dir_;
};

TEST(Resources, CandidatesInOrderSourceTreeThenBesideTheExecutableThenConfiguredThenTheBuildsCheckout) {
  const auto c = defaultModelCandidates("/opt/gapf-1/bin/gapf");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0], fs::path("models/gapf-yolov8n.onnx"));  // relative: path.json names it as --model would
  EXPECT_EQ(c[1], fs::path("/opt/gapf-1/share/gapf/models/gapf-yolov8n.onnx"));
  EXPECT_EQ(c[2].filename(), "gapf-yolov8n.onnx");
  EXPECT_TRUE(c[2].is_absolute());
  EXPECT_EQ(c[2].parent_path().parent_path().filename(), "gapf");
  EXPECT_EQ(c[3], fs::path(GAPF_SOURCE_DIR) / "models" / "gapf-yolov8n.onnx");
}

TEST(Resources, NoExecutablePathLeavesTheOtherThree) {
  const auto c = defaultModelCandidates({});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0], fs::path("models/gapf-yolov8n.onnx"));
  EXPECT_TRUE(c[1].is_absolute());
}

TEST_F(ResourcesTest, AnExplicitModelIsReturnedUntouchedEvenIfMissing) {
  EXPECT_EQ(resolveModel("no/such/model.onnx", {dir_ / "a.onnx"}), "no/such/model.onnx");
}

TEST_F(ResourcesTest, FirstExistingCandidateWins) {
  const fs::path second = touch("second/m.onnx");
  const fs::path third = touch("third/m.onnx");
  EXPECT_EQ(resolveModel("", {dir_ / "first/m.onnx", second, third}), second.string());
  const fs::path first = touch("first/m.onnx");
  EXPECT_EQ(resolveModel("", {first, second, third}), first.string());
}

TEST_F(ResourcesTest, AFolderIsNotAModel) {
  fs::create_directories(dir_ / "first/m.onnx");
  const fs::path second = touch("second/m.onnx");
  EXPECT_EQ(resolveModel("", {dir_ / "first/m.onnx", second}), second.string());
}

TEST_F(ResourcesTest, AnInstalledPrefixIsFoundFromTheExecutable) {
  const fs::path model = touch("prefix/share/gapf/models/gapf-yolov8n.onnx");
  const auto c = defaultModelCandidates(dir_ / "prefix/bin/gapf");
  ASSERT_GE(c.size(), 2u);
  EXPECT_EQ(c[1], model.lexically_normal());
  EXPECT_EQ(resolveModel("", {dir_ / "no-checkout/models/gapf-yolov8n.onnx", c[1]}), model.string());
}

TEST_F(ResourcesTest, NoneFoundNamesTheOptionAndEveryPlaceTried) {
  const fs::path a = dir_ / "a/gapf-yolov8n.onnx", b = dir_ / "b/gapf-yolov8n.onnx";
  try {
    resolveModel("", {a, b});
    FAIL() << "expected InputError";
  } catch (const gapf::InputError& e) {
    EXPECT_EQ(e.file(), "--model");
    const std::string what = e.what();
    EXPECT_NE(what.find(a.string()), std::string::npos) << what;
    EXPECT_NE(what.find(b.string()), std::string::npos) << what;
    EXPECT_EQ(what.rfind("--model: ", 0), 0u) << what;
  }
}

// The real executable in a source checkout: no --model reads models/gapf-yolov8n.onnx and writes
// exactly what --model models/gapf-yolov8n.onnx writes (the document names the same path).
TEST_F(ResourcesTest, DetectWithoutModelInACheckoutEqualsTheExplicitBundledModel) {
  const std::string frame = "data/sample/flight-01/frames/frame_0000.jpg";
  const std::string gapf = std::string(GAPF_BINARY_DIR) + "/pipeline/gapf --log-level warn detect --input " + frame;
  const auto run = [&](const std::string& extra, const fs::path& out) {
    const std::string cmd = "cd '" + std::string(GAPF_SOURCE_DIR) + "' && " + gapf + extra + " --out '" + out.string() +
                            "' >/dev/null 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run("", dir_ / "default"), 0);
  ASSERT_EQ(run(" --model models/gapf-yolov8n.onnx", dir_ / "explicit"), 0);
  const std::string by_default = gapf::testing::slurp(dir_ / "default/frame_0000.json");
  EXPECT_NE(by_default.find("\"path\": \"models/gapf-yolov8n.onnx\""), std::string::npos) << by_default;
  EXPECT_NE(by_default.find("\"detections\""), std::string::npos);
  EXPECT_EQ(by_default, gapf::testing::slurp(dir_ / "explicit/frame_0000.json"));
}

}  // namespace
