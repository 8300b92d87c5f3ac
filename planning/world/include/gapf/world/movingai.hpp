#pragma once
// Moving AI 3D voxel benchmark files (Brewer and Sturtevant, SoCS 2018; SPEC "Formats"):
//   .3dmap   "voxel X Y Z", then one "x y z" line per blocked voxel (0 <= x < X, ...).
//   .3dscen  "version 1", the map's file name, then one problem per line:
//            "sx sy sz gx gy gz optimal_length ratio".
// The optimal lengths are 26-connected grid paths (step costs 1, sqrt 2, sqrt 3, no corner
// cutting, out of bounds blocked). Voxel (x, y, z) covers [x, x+1) * resolution (and so on for y,
// z) in W, so its centre is (i + 0.5) * resolution: voxelCentre().
//
// Parse errors throw gapf::InputError with file and line ("<file>:<line>: <what>"); a missing
// file, or a folder, throws gapf::InputError naming it.
#include "gapf/common/frames.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gapf::world {

struct MovingAiMap {
  Eigen::Vector3i size = Eigen::Vector3i::Zero();  // X, Y, Z in voxels
  std::vector<Eigen::Vector3i> blocked;            // as listed (duplicates kept)
};

// Largest size per axis we accept: OctoMap keys are 16 bit, voxel index + 32768 must fit.
inline constexpr int kMovingAiMaxSize = 32767;

MovingAiMap loadMovingAiMap(const std::filesystem::path& map3d);
// `source` names the text in error messages (normally the file path).
MovingAiMap parseMovingAiMap(std::string_view text, const std::string& source);

struct MovingAiProblem {
  std::string map_name;    // the scenario's map file name (same for every problem of a file)
  Eigen::Vector3i start = Eigen::Vector3i::Zero();  // voxel indices
  Eigen::Vector3i goal = Eigen::Vector3i::Zero();
  double optimal_length = 0.0;  // in voxels (multiply by the resolution for metres)
  double ratio = 0.0;           // as given by the file (Moving AI: optimal / straight-line)
};

struct MovingAiScenarioFile {
  int version = 1;
  std::string map_file;  // as written in the file (relative to the scenario's folder)
  std::vector<MovingAiProblem> problems;
};

MovingAiScenarioFile loadMovingAiScenario(const std::filesystem::path& scen3d);
MovingAiScenarioFile parseMovingAiScenario(std::string_view text, const std::string& source);

// The map a scenario refers to: its map_file next to the scenario file (absolute paths kept).
std::filesystem::path movingAiMapPath(const std::filesystem::path& scen3d,
                                      const MovingAiScenarioFile& scenario);

// Voxel index -> metric centre in W: (i + 0.5) * resolution.
Vec3 voxelCentre(const Eigen::Vector3i& index, double resolution);
// Metric point -> index of the voxel that contains it: floor(p / resolution).
Eigen::Vector3i voxelIndexOf(const Vec3& p_W, double resolution);

}  // namespace gapf::world
