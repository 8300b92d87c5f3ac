#pragma once
// The real-scale sample (data/README-real-scale.md): a long flight line rendered by
// writeSequence, delivered the way a DJI aircraft delivers it — an MP4 with an SRT whose positions
// and heading carry seeded, time-correlated GNSS/compass errors — with the true poses and the
// ground truth kept apart in truth/.
#include "gapf/scene/dataset.hpp"

#include <cstdint>
#include <filesystem>
#include <string>

namespace gapf::scene {

struct RealScaleConfig {
  std::filesystem::path out;
  std::string name = "flight-02";  // OUT/<name>.mp4, OUT/<name>.SRT
  std::uint64_t seed = 21;          // world, look and noise
  int frames = 150;
  double length_m = 500.0;          // flight line (north), 40-60 m high
  double altitude_m = 45.0;
  double pitch_deg = -60.0;
  double hfov_deg = 60.0;
  int width = 1280, height = 720;
  double fps = 2.0;
  double strip_width_m = 100.0;     // world area across the line
  // Telemetry errors, each a first-order Gauss-Markov process (stationary sigma, correlation
  // time tau): GNSS and compass errors drift over tens of seconds rather than jump per frame.
  double gps_sigma_m = 1.0, gps_tau_s = 30.0;          // per axis (east, north)
  double altitude_sigma_m = 0.3, altitude_tau_s = 60.0;
  double heading_sigma_deg = 1.5, heading_tau_s = 20.0;
  int supersample = 1;
  int threads = 1;
  bool keep_frames = false;         // keep truth/frames/*.jpg (the MP4's source) after encoding
};

// Writes OUT/<name>.mp4 (mp4v), OUT/<name>.SRT (noisy, DJI Mini 3 / Mavic 3 bracket dialect),
// OUT/camera.json, OUT/mission.json, and OUT/truth/{poses.jsonl, telemetry.srt (exact), noise.jsonl,
// world.json, obstacles.json, gt_boxes.jsonl, camera.json}. Same config -> same files.
void writeRealScaleSample(const RealScaleConfig& cfg);

}  // namespace gapf::scene
