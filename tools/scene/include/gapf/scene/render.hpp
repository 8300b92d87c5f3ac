#pragma once
// CPU ray caster for aerial frames of a SceneWorld with exact ground-truth boxes.
//
// Every pixel's ray (through the pixel centre, pixel (u, v) covering [u, u+1) x [v, v+1), the
// convention of CameraIntrinsics with cx = width/2) is intersected with the ground plane z = 0 and
// with the objects whose projected bounds contain the pixel; the nearest hit is shaded (sun +
// sky ambient, cast shadows, procedural textures from seeded hashes, haze), then optional blur
// and sensor noise. An object-id buffer gives each object's visible pixels, and its ground-truth
// box is their tight bounding box.
#include "gapf/common/camera.hpp"
#include "gapf/common/obstacle_class.hpp"
#include "gapf/scene/world.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace gapf::scene {

struct RenderConfig {
  int supersample = 1;               // rays per pixel side (2 = 4 rays per pixel, box-filtered)
  int threads = 1;                   // shading threads (the output does not depend on it)
  double sun_azimuth_deg = 135.0;    // clockwise from north
  double sun_elevation_deg = 50.0;
  double ambient = 0.38;             // sky light relative to the sun
  double exposure = 1.0;             // multiplies the linear colour
  cv::Vec3d white_balance{1, 1, 1};  // B, G, R gains
  double haze_visibility_m = 900.0;  // distance at which haze reaches 63 %
  double blur_sigma_px = 0.0;        // Gaussian blur after shading (optics / motion)
  double noise_sigma = 0.0;          // additive sensor noise, in 8-bit units
  double vignetting = 0.0;           // darkening at the corners, 0..0.5
  double sun_intensity = 1.0;        // direct sun relative to full sunlight (overcast < 0.5)

  // Real-photo look (false: the classic look, unchanged for existing worlds and tests): leafy
  // crowns with gaps and self-shadow, leafless winter trees (branches and twigs), conifers,
  // lamp poles with arms, roofs with tiles/metal/membrane/gravel, roof units and skylights,
  // facades with windows, balconies and shop fronts, buses and people, paved plazas, sidewalks,
  // lane markings and zebra crossings, dead grass, snow patches and water.
  bool realistic = false;

  // Ground-truth filters (documented in README.md):
  double min_box_side_px = 4.0;        // drop if both sides are shorter than this
  int min_visible_pixels = 12;         // drop if fewer visible pixels
  double min_visible_fraction = 0.3;   // visible / unoccluded pixels (occlusion by other objects)
  double min_in_image_fraction = 0.3;  // in-image part of the projected 3D bounds (truncation)
};

// A RenderConfig with sun, colour, haze, blur and noise drawn for training-data variety.
RenderConfig randomRenderConfig(std::mt19937_64& rng);
// The same for the real-photo look: realistic = true, overcast skies as well as sun, wider white
// balance, stronger haze, blur and noise.
RenderConfig randomRealRenderConfig(std::mt19937_64& rng);

struct GtBox {
  ObstacleClass cls = ObstacleClass::Tree;
  cv::Rect2d box_px;             // tight box of the visible pixels, continuous pixel coordinates
  std::string object_id;         // id in the SceneWorld
  double visible_fraction = 1.0; // visible / unoccluded pixels of the object in the image
  int visible_pixels = 0;
};

struct RenderedFrame {
  cv::Mat bgr;                 // CV_8UC3, K.width x K.height
  std::vector<GtBox> boxes;    // kept boxes, in world order (trees, poles, signs, buildings)
  std::vector<GtBox> dropped;  // boxes removed by the filters (for diagnostics)
};

// Renders the world seen from pose T_W_C with intrinsics K (distortion is ignored: frames are
// undistorted). `seed` drives per-frame randomness only (sensor noise); the world's appearance
// is fixed by the world itself, so a sequence looks consistent. Same inputs -> same bytes.
RenderedFrame render(const SceneWorld& world, const CameraIntrinsics& K, const Transform& T_W_C,
                     const RenderConfig& cfg, std::uint64_t seed);

}  // namespace gapf::scene
