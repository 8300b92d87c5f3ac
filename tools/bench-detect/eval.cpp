// gapf-eval-detect: the accuracy check of detector variants on the same freshly rendered frames
// (gapf::scene, a dataset seed never used in training), so that a speed change is kept only if its
// detections stay the same: mAP@0.5 (COCO 101-point, per class and mean, conf 0.001), recall of
// small objects at conf 0.25, and how many frames give byte-identical detection records (boxes to
// 0.01 px, scores to 1e-4, as gapf detect writes them) against the first variant.
//
//   gapf-eval-detect --variants stock,gapf [--count 50] [--seed 424242] [--frame 640x640]
//
// Variants: stock (the graph as exported), gapf (DetectorConfig defaults), rect (input padded to
// the frame's aspect only), tiles (tiled inference, auto rule, see tiling.hpp), and combinations joined by '+', e.g. gapf+tiles.
#include "gapf/common/camera.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/common/log.hpp"
#include "gapf/detect/detector.hpp"
#include "gapf/scene/dataset.hpp"
#include "gapf/scene/render.hpp"
#include "gapf/scene/world.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include "gapf/scene/average_precision.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

using namespace gapf;
namespace fs = std::filesystem;
using gapf::scene::averagePrecision;
using gapf::scene::iou;
using gapf::scene::Scored;

namespace {

struct Variant {
  std::string name;
  detect::DetectorConfig cfg;
};

Variant parseVariant(const std::string& spec) {
  Variant v;
  v.name = spec;
  v.cfg.conf_threshold = 0.001f;  // the whole precision-recall curve
  std::stringstream ss(spec);
  std::string part;
  while (std::getline(ss, part, '+')) {
    if (part == "stock") v.cfg.fuse_silu = false;
    else if (part == "gapf") {
    } else if (part == "rect") v.cfg.rect_input = true;
    else if (part == "tiles") {
      v.cfg.tiling.mode = detect::TilingConfig::Mode::Auto;
    } else if (part.rfind("tiles=", 0) == 0) {
      v.cfg.tiling = detect::parseTiling(part.substr(6));
    }
    else throw InputError("unknown variant part '" + part + "' (stock, gapf, rect, tiles)");
  }
  return v;
}

// The detection record as gapf detect writes it (0.01 px, 1e-4 score): equal strings = same output.
std::string record(const std::vector<detect::Detection>& dets, float min_score) {
  std::string s;
  char b[160];
  for (const auto& d : dets) {
    if (d.score < min_score) continue;
    std::snprintf(b, sizeof b, "%d %.2f %.2f %.2f %.2f %.4f;", d.class_id, d.box.x1, d.box.y1, d.box.x2, d.box.y2,
                  d.score);
    s += b;
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gapf-eval-detect: accuracy of detector variants on the same fresh rendered frames"};
  std::vector<std::string> variants{"stock", "gapf"};
  int count = 50, threads = -1;
  std::uint64_t seed = 424242;
  std::string frame = "640x640", model = (fs::path(GAPF_SOURCE_DIR) / "models" / "gapf-yolov8n.onnx").string();
  double small_px = 32;
  app.add_option("--variants", variants, "Variants to compare (the first is the reference)")->delimiter(',')
      ->capture_default_str();
  app.add_option("--count", count, "Frames")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "Dataset seed (training used 1000, validation 900000)")->capture_default_str();
  app.add_option("--frame", frame, "Frame size WxH (the dataset camera's field of view over this width)")
      ->capture_default_str();
  app.add_option("--model", model, "ONNX model")->capture_default_str();
  app.add_option("--small", small_px, "Small object: shorter box side below this many frame pixels")
      ->capture_default_str();
  app.add_option("--threads", threads, "cv::setNumThreads");
  CLI11_PARSE(app, argc, argv);
  log::setLevel(log::Level::Warn);
  if (threads >= 0) cv::setNumThreads(threads);
  int W = 0, H = 0;
  char x = 0;
  std::istringstream fs_in(frame);
  if (!(fs_in >> W >> x >> H) || x != 'x' || W <= 0 || H <= 0) {
    std::fprintf(stderr, "gapf-eval-detect: --frame must be WxH\n");
    return 2;
  }
  try {
    std::vector<Variant> vs;
    std::vector<std::unique_ptr<detect::Detector>> dets;
    for (const auto& s : variants) {
      vs.push_back(parseVariant(s));
      dets.push_back(std::make_unique<detect::Detector>(model, detect::ClassMap{}, vs.back().cfg));
    }
    const size_t nv = vs.size();
    std::vector<std::array<std::vector<Scored>, 4>> scored(nv);
    std::array<std::vector<std::vector<cv::Rect2d>>, 4> truth;
    for (auto& t : truth) t.resize(static_cast<size_t>(count));
    std::vector<int> identical(nv, 0), small_found(nv, 0), all_found(nv, 0);
    std::vector<double> seconds(nv, 0.0);
    int small_total = 0, all_total = 0;
    scene::DatasetConfig cfg;
    cfg.seed = seed;
    cfg.count = count;
    cfg.size = 640;
    for (int i = 0; i < count; ++i) {
      const scene::SceneWorld world = scene::generateWorld(cfg.world, scene::datasetWorldSeed(cfg, i));
      const scene::FrameSample s = scene::sampleDatasetFrame(cfg, world, i);
      CameraIntrinsics K = s.K;
      if (W != 640 || H != 640) {
        const double hfov = 2.0 * std::atan(s.K.cx / s.K.fx) * 180.0 / M_PI;
        K = CameraIntrinsics::fromHorizontalFov(W, H, hfov);
      }
      const scene::RenderedFrame fr = scene::render(world, K, s.T_W_C, s.render, s.frame_seed);
      std::vector<uchar> jpeg;
      cv::imencode(".jpg", fr.bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, s.jpeg_quality});
      const cv::Mat bgr = cv::imdecode(jpeg, cv::IMREAD_COLOR);
      for (const auto& b : fr.boxes) {
        truth[static_cast<size_t>(b.cls)][static_cast<size_t>(i)].push_back(b.box_px);
        ++all_total;
        small_total += std::min(b.box_px.width, b.box_px.height) < small_px;
      }
      std::string ref;
      for (size_t v = 0; v < nv; ++v) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto out = dets[v]->detect(bgr);
        seconds[v] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::string rec = record(out, 0.25f);
        if (v == 0) ref = rec;
        identical[v] += rec == ref;
        for (const auto& d : out) {
          if (d.discarded()) continue;
          scored[v][static_cast<size_t>(*d.obstacle_class)].push_back(
              {d.score, i, cv::Rect2d(d.box.x1, d.box.y1, d.box.x2 - d.box.x1, d.box.y2 - d.box.y1)});
        }
        // Recall at the default threshold 0.25, any class-correct box with IoU >= 0.5.
        for (const auto& b : fr.boxes) {
          bool hit = false;
          for (const auto& d : out) {
            if (d.score < 0.25f || d.discarded() || *d.obstacle_class != b.cls) continue;
            if (iou(b.box_px, cv::Rect2d(d.box.x1, d.box.y1, d.box.x2 - d.box.x1, d.box.y2 - d.box.y1)) >= 0.5) {
              hit = true;
              break;
            }
          }
          all_found[v] += hit;
          small_found[v] += hit && std::min(b.box_px.width, b.box_px.height) < small_px;
        }
      }
    }
    std::printf("gapf-eval-detect: %d frames %dx%d, seed %llu, model %s; %d objects, %d small (< %.0f px)\n", count, W,
                H, static_cast<unsigned long long>(seed), fs::path(model).filename().string().c_str(), all_total,
                small_total, small_px);
    std::printf("%-22s | %7s | %-35s | %-12s | %-12s | %-10s | %s\n", "variant", "mAP@0.5", "AP tree/pole/sign/building",
                "recall@0.25", "small recall", "identical", "s/frame");
    for (size_t v = 0; v < nv; ++v) {
      double sum = 0;
      int n = 0;
      std::string aps;
      char b[32];
      for (int c = 0; c < 4; ++c) {
        const double ap = averagePrecision(scored[v][static_cast<size_t>(c)], truth[static_cast<size_t>(c)]);
        std::snprintf(b, sizeof b, "%s%.3f", c ? "/" : "", ap);
        aps += b;
        if (ap >= 0) {
          sum += ap;
          ++n;
        }
      }
      std::printf("%-22s | %7.3f | %-35s | %5.3f        | %5.3f        | %3d/%-3d    | %.3f\n", vs[v].name.c_str(),
                  n ? sum / n : 0.0, aps.c_str(), all_total ? double(all_found[v]) / all_total : 0.0,
                  small_total ? double(small_found[v]) / small_total : 0.0, identical[v], count, seconds[v] / count);
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "gapf-eval-detect: %s\n", e.what());
    return 2;
  }
  return 0;
}
