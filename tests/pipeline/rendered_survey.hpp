#pragma once
// A rendered DJI survey (`gapf-render dji-survey`) mapped through the library from the renderer's
// exact boxes (truth/boxes.jsonl): the photos' own metadata give the poses and cameras, as in
// gapf run, so that a test checks lifting and fusion against the truth world without the
// detector's errors. Tests that include it link gapf_scene.
#include "gapf/common/obstacle.hpp"
#include "gapf/mapping/fusion.hpp"
#include "gapf/mapping/geo.hpp"
#include "gapf/mapping/obstacle_map.hpp"
#include "gapf/mapping/photo_metadata.hpp"
#include "gapf/mapping/terrain.hpp"
#include "gapf/scene/world.hpp"
#include "gapf/scene/world_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace gapf::testing {

inline int renderSurvey(const std::string& args) {
  const std::string cmd = std::string(GAPF_BINARY_DIR) + "/tools/scene/gapf-render dji-survey " + args + " >/dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WEXITSTATUS(rc);
}

inline mapping::GeoFrame surveyGeo(const std::filesystem::path& dir) {
  std::ifstream in(dir / "truth" / "survey.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  return mapping::GeoFrame(s["home"]["lat"].get<double>(), s["home"]["lon"].get<double>(), s["home"]["alt"].get<double>());
}

// The fused map of `photos` (a folder of the survey) from the truth boxes, over `terrain`
// (nullptr: flat at the take-off height).
inline std::vector<mapping::FusedObstacle> mapFromTruthBoxes(const std::filesystem::path& dir, const std::filesystem::path& photos,
                                                             std::shared_ptr<const mapping::Terrain> terrain,
                                                             const mapping::LiftConfig& lift = {}, const mapping::FusionConfig& fusion = {}) {
  mapping::PhotoTrackConfig pc;
  pc.ground_altitude_given = true;
  mapping::TelemetryTrack track = mapping::loadPhotoFolder(photos, pc);
  track.resolve(surveyGeo(dir));
  std::optional<mapping::ObstacleMapper> mapper;
  std::ifstream in(dir / "truth" / "boxes.jsonl");
  std::string line;
  int i = 0;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    const auto pose = track.findFrame(j["frame"].get<std::string>());
    if (!pose || !pose->p_W || !pose->camera) continue;
    std::vector<mapping::Detection2D> dets;
    for (const auto& b : j["boxes"])
      dets.push_back({b["box"][0].get<double>(), b["box"][1].get<double>(), b["box"][2].get<double>(), b["box"][3].get<double>(),
                      *parseObstacleClass(b["class"].get<std::string>()), 0.9});
    if (!mapper) mapper.emplace(*pose->camera, lift, fusion, terrain);
    mapper->addFrame(i++, *pose->camera, mapping::cameraPoseOf(*pose), dets);
  }
  return mapper ? mapper->obstacles() : std::vector<mapping::FusedObstacle>{};
}

inline scene::SceneWorld surveyWorld(const std::filesystem::path& dir) { return scene::loadWorld(dir / "truth" / "world.json"); }

// The fused obstacle of the same class nearest to `truth` horizontally (centre to centre).
struct TruthMatch {
  const mapping::FusedObstacle* fused = nullptr;
  double horizontal_m = 1e9;
};
inline TruthMatch nearestFused(const gapf::Obstacle& truth, const std::vector<mapping::FusedObstacle>& fused) {
  TruthMatch m;
  for (const auto& f : fused) {
    if (f.obstacle.cls != truth.cls) continue;
    const double d = (f.obstacle.p_W.head<2>() - truth.p_W.head<2>()).norm();
    if (d < m.horizontal_m) m = {&f, d};
  }
  return m;
}

}  // namespace gapf::testing
