#pragma once
// gapf run's own settings declared once (src/run_params.cpp), as the modules declare theirs
// (gapf/common/param_visitor.hpp): key, range, doc; the default is RunConfig's initialiser. They
// give gapf run's options (name, default, range, help: src/cli_params.hpp), the range check of
// a RunConfig (checkParams(cfg, "gapf run")) and the run-settings table of README.md "Settings".
#include "gapf/common/param_visitor.hpp"
#include "gapf/pipeline/run.hpp"

#include <string>

namespace gapf::pipeline {

void visitParams(ParamVisitor& v, CoverageConfig& c);
void visitParams(ParamVisitor& v, RunConfig& c);  // the inflation (mapping's InflationConfig) inline

// The table of README.md "Settings" (between "run-settings:begin" and "run-settings:end"),
// generated from the declarations and RunConfig{}.
std::string runSettingsMarkdown();

}  // namespace gapf::pipeline
