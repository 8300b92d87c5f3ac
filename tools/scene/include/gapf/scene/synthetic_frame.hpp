#pragma once
// A seeded aerial-looking frame without a scene: textured ground, roof boxes, tree discs and
// (optionally) thin pole bars. For detector inputs where only the pixels' statistics matter
// (gapf-bench-detect's timing frames, the bundled-model decode test), not what they show.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>

namespace gapf::scene {

struct SyntheticFrameStyle {
  int shapes = 8;                   // roof boxes (and as many discs, and bars)
  int box_min = 40, box_max = 160;  // box edge [px]
  int disc_min = 15, disc_max = 60; // disc radius [px]
  bool bars = true;                 // a thin dark bar per shape
};

inline cv::Mat syntheticFrame(cv::Size size, std::uint64_t seed, const SyntheticFrameStyle& style = {}) {
  cv::RNG rng(seed);
  cv::Mat f(size, CV_8UC3);
  rng.fill(f, cv::RNG::NORMAL, cv::Scalar(70, 110, 80), cv::Scalar(18, 18, 18));
  for (int k = 0; k < style.shapes; ++k) {
    const cv::Point p(rng.uniform(0, size.width), rng.uniform(0, size.height));
    cv::rectangle(f, p, p + cv::Point(rng.uniform(style.box_min, style.box_max), rng.uniform(style.box_min, style.box_max)),
                  cv::Scalar(rng.uniform(90, 200), rng.uniform(90, 200), rng.uniform(90, 200)), cv::FILLED);
    cv::circle(f, {rng.uniform(0, size.width), rng.uniform(0, size.height)}, rng.uniform(style.disc_min, style.disc_max),
               cv::Scalar(30, rng.uniform(90, 150), 40), cv::FILLED);
    if (!style.bars) continue;
    const int x = rng.uniform(0, size.width);
    cv::line(f, {x, rng.uniform(0, size.height)}, {x + rng.uniform(-5, 5), rng.uniform(0, size.height)},
             cv::Scalar(50, 50, 50), 4);
  }
  return f;
}

}  // namespace gapf::scene
