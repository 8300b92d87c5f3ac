#pragma once
// Every mapping setting declared once (src/params.cpp): one visitParams line per field, its JSON
// key, range and doc; the default is the member's initialiser. The declarations drive the
// mapping configuration's JSON reader and writer (json_adapter.cpp, `gapf run --config`), the
// range checks of the constructors (Lifter, ObstacleFuser, inflateForPlanning: an InputError
// naming the key), the settings table of mapping/README.md (mappingSettingsMarkdown, checked by
// tests/mapping/test_config.cpp) and gapf run's options that set them (--gps-sigma, --k-sigma, ...).
// Machinery: gapf/common/param_visitor.hpp.
#include "gapf/common/param_visitor.hpp"
#include "gapf/mapping/config.hpp"
#include "gapf/mapping/uncertainty.hpp"

#include <string>

namespace gapf::mapping {

void visitParams(ParamVisitor& v, LiftConfig& c);
void visitParams(ParamVisitor& v, PoseNoise& c);
void visitParams(ParamVisitor& v, UncertaintyModel& c);  // PoseNoise inline
void visitParams(ParamVisitor& v, ParallaxConfig& c);
void visitParams(ParamVisitor& v, FusionConfig& c);  // threat and uncertainty inline, "parallax" nested
void visitParams(ParamVisitor& v, AttitudeDefaults& c);
void visitParams(ParamVisitor& v, SrtConfig& c);
void visitParams(ParamVisitor& v, ResolveConfig& c);
void visitParams(ParamVisitor& v, InflationConfig& c);
// The JSON form of config.hpp: "lift", "fusion", "attitude", "srt", "resolve", "octomap".
void visitParams(ParamVisitor& v, MappingConfig& c);

// The settings tables of mapping/README.md (between "settings:begin" and "settings:end").
std::string mappingSettingsMarkdown();

}  // namespace gapf::mapping
