// gapf-bench-detect: times gapf::detect per frame, split into preprocess (letterbox + blob), forward
// (OpenCV DNN) and postprocess (DFL/anchor decode, NMS, mapping to frame pixels, class map), at the
// input sizes asked for (default 640 and 320). Target of issue 3: pre + post <= 10% of forward.
//
// A model exported at one size runs at another through DetectorConfig::input_size (cut heads are
// size-agnostic), so one 640 export serves both sizes; --model can be given several times (e.g. a
// native 320 export), each is run at every --sizes entry ("native" = as exported).
#include "gapf/common/log.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/scene/synthetic_frame.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <sstream>

namespace fs = std::filesystem;
using namespace gapf::detect;

namespace {

// Larger shapes than the default and no bars (the frames these timings were measured on).
const gapf::scene::SyntheticFrameStyle kTimingFrames{12, 60, 240, 20, 80, false};

struct Stats {
  double mean = 0, median = 0, p90 = 0;
};
Stats stats(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  std::sort(v.begin(), v.end());
  s.median = v[v.size() / 2];
  s.p90 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.9 * v.size()))];
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gapf-bench-detect: per-frame preprocess / forward / postprocess time of the YOLOv8 detector"};
  std::vector<std::string> models;
  std::vector<std::string> sizes{"640", "320"};
  int frames = 20, warmup = 3, threads = -1;
  std::string frame_size = "1920x1080", input;
  std::uint64_t seed = 1;
  float conf = 0.25f;
  app.add_option("--model", models, "ONNX model(s) (default: models/gapf-yolov8n.onnx of the source tree)");
  app.add_option("--sizes", sizes, "Input sizes (square), or 'native'")->delimiter(',')->capture_default_str();
  app.add_option("--frames", frames, "Timed frames per size")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "Untimed frames first")->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--frame-size", frame_size, "Synthetic frame size WxH")->capture_default_str();
  app.add_option("--input", input, "Use this image instead of synthetic frames");
  app.add_option("--seed", seed, "Seed of the synthetic frames")->capture_default_str();
  app.add_option("--threads", threads, "cv::setNumThreads (default: OpenCV's choice)");
  app.add_option("--conf", conf, "Score threshold")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  gapf::log::setLevel(gapf::log::Level::Warn);
  bool native_320 = false;
  if (models.empty()) {
    models.push_back((fs::path(GAPF_SOURCE_DIR) / "models" / "gapf-yolov8n.onnx").string());
    // The bundled 320 export too, if there is one (run at its own size only).
    const fs::path m320 = fs::path(GAPF_SOURCE_DIR) / "models" / "gapf-yolov8n-320.onnx";
    if (fs::exists(m320)) {
      models.push_back(m320.string());
      native_320 = true;
    }
  }
  if (threads >= 0) cv::setNumThreads(threads);

  std::vector<cv::Mat> images;
  if (!input.empty()) {
    cv::Mat img = cv::imread(input, cv::IMREAD_COLOR);
    if (img.empty()) {
      std::fprintf(stderr, "gapf-bench-detect: cannot read image %s\n", input.c_str());
      return 2;
    }
    images.push_back(img);
  } else {
    int w = 0, h = 0;
    char x = 0;
    std::istringstream ss(frame_size);
    if (!(ss >> w >> x >> h) || x != 'x' || w <= 0 || h <= 0) {
      std::fprintf(stderr, "gapf-bench-detect: --frame-size must be WxH, got %s\n", frame_size.c_str());
      return 2;
    }
    for (int k = 0; k < 4; ++k) images.push_back(gapf::scene::syntheticFrame({w, h}, seed + k, kTimingFrames));
  }

  std::printf("gapf-bench-detect: OpenCV %s, %d thread(s), frame %dx%d, %d timed frames (+%d warm-up)\n",
              CV_VERSION, cv::getNumThreads(), images[0].cols, images[0].rows, frames, warmup);
  std::printf("%-34s %7s | %-22s | %-22s | %-22s | %8s | %s\n", "model", "input", "preprocess ms mean/p50/p90",
              "forward ms mean/p50/p90", "postproc ms mean/p50/p90", "(pre+post)", "dets");
  int rc = 0;
  for (const auto& model : models) {
    const bool only_native = native_320 && model == models.back();
    for (const auto& size : only_native ? std::vector<std::string>{"native"} : sizes) {
      DetectorConfig cfg;
      cfg.conf_threshold = conf;
      if (size != "native") {
        try {
          const int s = std::stoi(size);
          cfg.input_size = {s, s};
        } catch (const std::exception&) {
          std::fprintf(stderr, "gapf-bench-detect: bad size '%s'\n", size.c_str());
          return 2;
        }
      }
      try {
        const Detector det(model, {}, cfg);
        std::vector<double> pre, fwd, post;
        std::size_t dets = 0;
        for (int i = 0; i < warmup + frames; ++i) {
          DetectTiming t;
          const auto d = det.detect(images[i % images.size()], &t);
          if (i < warmup) continue;
          pre.push_back(t.preprocess_ms);
          fwd.push_back(t.forward_ms);
          post.push_back(t.postprocess_ms);
          dets += d.size();
        }
        const Stats a = stats(pre), b = stats(fwd), c = stats(post);
        const double ratio = (a.mean + c.mean) / b.mean;
        char in_text[32];
        std::snprintf(in_text, sizeof in_text, "%dx%d", det.info().input_size.width, det.info().input_size.height);
        std::printf("%-34s %7s | %6.2f %6.2f %6.2f   | %6.1f %6.1f %6.1f   | %6.2f %6.2f %6.2f   | %6.1f%%  | %.1f/frame%s\n",
                    fs::path(model).filename().string().c_str(), in_text, a.mean, a.median, a.p90, b.mean, b.median,
                    b.p90, c.mean, c.median, c.p90, 100.0 * ratio, double(dets) / frames,
                    ratio <= 0.10 ? "" : "  (pre+post above 10% of forward)");
      } catch (const gapf::InputError& e) {
        std::fprintf(stderr, "gapf-bench-detect: %s\n", e.what());
        rc = 2;
      }
    }
  }
  return rc;
}
