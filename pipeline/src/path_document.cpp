#include "path_document.hpp"

#include "gapf/pipeline/version.hpp"

namespace gapf::pipeline {

nlohmann::json pathDocument(const PathDocumentParts& p) {
  nlohmann::json doc = {{"format", planning::kPathFormat},
                        {"version", planning::kPathVersion},
                        {"generator", kGenerator},
                        {"planner", {{"name", p.planner}, {"parameters", planning::plannerConfigJson(p.planner, *p.configs)}}},
                        {"seed", p.seed},
                        {"safety_radius_m", p.safety_radius_m},
                        {"start", p.start},
                        {"goal", p.goal},
                        {"straight_line_m", p.straight_line_m}};
  doc.update(planning::planResultJson(*p.result, p.tree));
  if (!p.timings) {
    doc["statistics"].erase("stage_seconds");
    doc["statistics"].erase("total_seconds");
  }
  return doc;
}

}  // namespace gapf::pipeline
