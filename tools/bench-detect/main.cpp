// gapf-bench-detect: times gapf::detect per frame, split into preprocess (letterbox + blob), forward
// (OpenCV DNN) and postprocess (DFL/anchor decode, NMS, mapping to frame pixels, class map), at the
// input sizes asked for (default 640 and 320). Target: pre + post <= 10% of forward.
//
// A model exported at one size runs at another through DetectorConfig::input_size (cut heads are
// size-agnostic), so one 640 export serves both sizes; --model can be given several times (e.g. a
// native 320 export), each is run at every --sizes entry ("native" = as exported).
//
// --peer ort: OpenCV DNN (the graph as exported, and with the Detector's defaults) against ONNX
// Runtime (tools/bench-detect/ort-peer.mjs, npm onnxruntime-node; benchmark only) on the same file
// and input tensor, thread count by thread count, alternating rounds (README.md beside this file).
#include "gapf/common/log.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/scene/synthetic_frame.hpp"
#include "peer.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include <unistd.h>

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

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct PeerOptions {
  std::string ort_dir;
  std::vector<int> threads{1, 2};
  int rounds = 6;
  int frames = 10;
  int warmup = 2;
};

// OpenCV DNN against ONNX Runtime on the same file and the same input tensor, thread count by thread
// count, in alternating rounds (the order inside a round flips each round, so neither side always
// runs right after the other's warm-up). Each round: warm-up, then `frames` timed forwards a side;
// the round's ratio is median(OpenCV) / median(ORT); the summary is the median of the round ratios,
// which stays meaningful on a machine where other jobs change the absolute times between rounds.
int runPeer(const std::string& model, const DetectorConfig& base, const std::vector<cv::Mat>& images,
            const PeerOptions& po) {
  std::signal(SIGPIPE, SIG_IGN);  // a peer that dies must not kill the benchmark
  const fs::path script = fs::path(GAPF_SOURCE_DIR) / "tools" / "bench-detect" / "ort-peer.mjs";
  const Detector probe(model, {}, base);
  const cv::Size in = probe.info().input_size;
  if (in != probe.info().exported_size) {
    std::fprintf(stderr, "gapf-bench-detect: --peer runs the model at its exported size (ONNX Runtime runs the file as is)\n");
    return 2;
  }
  // The same tensor for both: gapf's own preprocessing of the first frame.
  const cv::Mat blob = probe.preprocess(images[0]);
  char tmpl[] = "/tmp/gapf-bench-detect-blob-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) {
    std::fprintf(stderr, "gapf-bench-detect: cannot create a temporary file\n");
    return 2;
  }
  close(fd);
  const std::string blob_path = tmpl;
  {
    std::ofstream f(blob_path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(blob.ptr<float>()), static_cast<std::streamsize>(blob.total() * sizeof(float)));
  }
  const std::string shape = "1,3," + std::to_string(in.height) + "," + std::to_string(in.width);
  std::printf("gapf-bench-detect --peer ort: OpenCV %s vs ONNX Runtime, model %s, input %dx%d (same tensor), "
              "%d round(s) x %d timed forwards (+%d warm-up) a side, alternating\n",
              CV_VERSION, fs::path(model).filename().string().c_str(), in.width, in.height, po.rounds, po.frames,
              po.warmup);
  int rc = 0;
  for (int t : po.threads) {
    cv::setNumThreads(t);
    std::vector<std::string> argv{"node", script.string(), "--model", model, "--input", blob_path, "--shape", shape,
                                  "--threads", std::to_string(t)};
    if (!po.ort_dir.empty()) {
      argv.push_back("--ort-dir");
      argv.push_back(po.ort_dir);
    }
    gapf::bench::PeerProcess peer(argv);
    if (!peer.ready()) {
      std::printf("ONNX Runtime peer unavailable (%s): OpenCV DNN alone\n", peer.error().c_str());
    }
    // "before": the graph as exported, none of the Detector's rewrites; "after": the defaults.
    DetectorConfig stock_cfg = base;
    stock_cfg.fuse_silu = false;
    const Detector stock(model, {}, stock_cfg);
    const Detector tuned(model, {}, base);
    auto cvTimes = [&](const Detector& det, int n) {
      std::vector<double> ms;
      for (int i = 0; i < n; ++i) {
        DetectTiming tm;
        det.detect(images[i % images.size()], &tm);
        ms.push_back(tm.forward_ms);
      }
      return ms;
    };
    std::printf("threads %d (cv::setNumThreads; ORT intra-op %d, inter-op 1)%s\n", t, t,
                peer.ready() ? "" : "  [ORT missing]");
    std::printf("  %5s | %14s | %14s | %10s | %12s | %12s\n", "round", "OpenCV stock", "OpenCV gapf", "ORT",
                "stock/ORT", "gapf/ORT");
    std::vector<double> r_stock, r_tuned, m_stock, m_tuned, m_ort;
    for (int r = 0; r < po.rounds; ++r) {
      double ms[3] = {0, 0, 0};  // stock, tuned, ort
      auto side = [&](int k) {
        if (k == 2) {
          if (!peer.ready()) return;
          if (po.warmup > 0) peer.run(po.warmup);
          const auto v = peer.run(po.frames);
          if (v.empty()) std::fprintf(stderr, "gapf-bench-detect: ORT peer: %s\n", peer.error().c_str());
          ms[2] = median(v);
          return;
        }
        const Detector& det = k == 0 ? stock : tuned;
        cvTimes(det, po.warmup);
        ms[k] = median(cvTimes(det, po.frames));
      };
      for (int k = 0; k < 3; ++k) side((k + r) % 3);  // rotate the order each round
      m_stock.push_back(ms[0]);
      m_tuned.push_back(ms[1]);
      if (ms[2] > 0) {
        m_ort.push_back(ms[2]);
        r_stock.push_back(ms[0] / ms[2]);
        r_tuned.push_back(ms[1] / ms[2]);
        std::printf("  %5d | %14.1f | %14.1f | %10.1f | %12.2f | %12.2f\n", r + 1, ms[0], ms[1], ms[2], ms[0] / ms[2],
                    ms[1] / ms[2]);
      } else {
        std::printf("  %5d | %14.1f | %14.1f | %10s | %12s | %12s\n", r + 1, ms[0], ms[1], "-", "-", "-");
      }
    }
    if (!m_ort.empty()) {
      auto range = [](const std::vector<double>& v) {
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        char b[64];
        std::snprintf(b, sizeof b, "%.2f-%.2f", *lo, *hi);
        return std::string(b);
      };
      std::printf("  threads %d: OpenCV/ORT (median of round ratios): stock %.2f (%s), gapf %.2f (%s); median ms: "
                  "stock %.1f, gapf %.1f, ORT %.1f\n", t, median(r_stock), range(r_stock).c_str(), median(r_tuned),
                  range(r_tuned).c_str(), median(m_stock), median(m_tuned), median(m_ort));
    } else {
      std::printf("  threads %d: median ms: stock %.1f, gapf %.1f (no ORT)\n", t, median(m_stock), median(m_tuned));
    }
  }
  std::remove(blob_path.c_str());
  return rc;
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
  std::string peer;
  PeerOptions po;
  app.add_option("--peer", peer, "Side-by-side with another runtime on the same model: 'ort' (ONNX Runtime, "
                                 "from the npm package onnxruntime-node; see tools/bench-detect/README.md)")
      ->check(CLI::IsMember({"ort"}));
  app.add_option("--ort-dir", po.ort_dir, "Folder whose node_modules holds onnxruntime-node (default: "
                                          "$GAPF_ORT_DIR, then tools/bench-detect)");
  app.add_option("--rounds", po.rounds, "--peer: alternating rounds per thread count")->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--peer-threads", po.threads, "--peer: thread counts to compare")->delimiter(',')
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // rows appear as the rounds finish, also into a file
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

  if (!peer.empty()) {
    DetectorConfig cfg;
    cfg.conf_threshold = conf;
    po.frames = frames;
    po.warmup = warmup;
    try {
      return runPeer(models.front(), cfg, images, po);
    } catch (const gapf::InputError& e) {
      std::fprintf(stderr, "gapf-bench-detect: %s\n", e.what());
      return 2;
    }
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
