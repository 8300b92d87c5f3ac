#pragma once
// gapf-render dji-survey: a lawnmower photo survey over a rendered world, written as a DJI drone
// writes its stills (EXIF GPS and lens, XMP drone-dji:, or the DJI MakerNotes of older models),
// with the truth apart (tools/scene/README.md "DJI photo survey").
#include <CLI/CLI.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

namespace gapf::scene {

struct DjiSurveyConfig {
  std::filesystem::path out;
  std::uint64_t seed = 1;
  double area_m = 160.0;           // square survey area, centred on the origin
  double altitude_m = 100.0;       // above the take-off ground (z = 0)
  double forward_overlap = 0.75;   // of consecutive photos along a line
  double side_overlap = 0.65;      // of neighbouring lines
  int width = 800, height = 600;   // 4:3, the FC220's still aspect
  double building_height_min_m = 5.0, building_height_max_m = 40.0;
  double home_lat = 47.397742, home_lon = 8.545594, ground_alt_m = 488.0;  // take-off point = W's origin
  // Nadir photos of every other line carry the gimbal-lock pair yaw = heading + 100, roll = -100
  // in their XMP (the same rotation), as DJI files do.
  bool gimbal_lock_pairs = true;
  int threads = 1;
  // Sloped terrain: the ground rises by slope_percent towards slope_azimuth_deg (clockwise from
  // north) through the take-off point; every object stands on it (a building's base at its
  // footprint's lowest corner). The flight stays at altitude_m above the take-off ground, as DJI's
  // RelativeAltitude is. 0: flat ground, no DEM written.
  double slope_percent = 0.0;
  double slope_azimuth_deg = 45.0;
  double dem_pixel_m = 2.0;  // the DEM's cell in UTM metres
};

// Writes OUT/photos (XMP + EXIF), OUT/photos-makernotes (EXIF + DJI MakerNotes, no XMP: its
// altitudes are above sea level only) and OUT/truth (world.json, poses.jsonl, survey.json, and
// boxes.jsonl: each photo's exact ground-truth boxes). With a slope, also OUT/dem.tif: the
// ground's height above sea level as a GeoTIFF (GDAL) in the UTM zone of the home point.
void writeDjiSurvey(const DjiSurveyConfig& cfg);

void addDjiSurveyCommand(CLI::App& app, DjiSurveyConfig& cfg);

}  // namespace gapf::scene
