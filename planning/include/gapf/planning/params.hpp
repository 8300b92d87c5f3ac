#pragma once
// Every planner parameter is declared once, in one visitParams() line per field (params.cpp):
// its JSON key, its range and its doc; the default is the struct member's initialiser
// (config.hpp). The machinery (Range, ParamVisitor, the JSON reader and writer, the validator,
// the table writer) is gapf::world's (gapf/common/param_visitor.hpp). The declarations drive the
// JSON reader and writer (json_adapter.cpp), the planners' constructor checks (validateParams)
// and the parameter table of planning/README.md (parameterTableMarkdown, checked by
// tests/planning/test_param_table.cpp).
//
// Adding a field: the member in config.hpp, one line in that struct's visitParams in params.cpp.
#include "gapf/common/param_visitor.hpp"
#include "gapf/planning/config.hpp"

#include <string>

namespace gapf::planning {

void visitParams(ParamVisitor& v, PotentialConfig& c);
void visitParams(ParamVisitor& v, ApfConfig& c);
void visitParams(ParamVisitor& v, RrtConfig& c);
void visitParams(ParamVisitor& v, ConnectConfig& c);
void visitParams(ParamVisitor& v, GapfConfig& c);
void visitParams(ParamVisitor& v, ApfPsoConfig& c);
void visitParams(ParamVisitor& v, ModRrtStarConfig& c);
void visitParams(ParamVisitor& v, PathProcessingConfig& c);


// Checks every declared range of `config`; throws gapf::InputError
// "<owner>: <key> <requirement>" (e.g. "apf: step must be > 0", nested keys dotted:
// "gapf: connect.range must be >= 0 ...") for the first field out of range.
void validateParams(const ApfConfig& config, const std::string& owner);
void validateParams(const RrtConfig& config, const std::string& owner);
void validateParams(const GapfConfig& config, const std::string& owner);
void validateParams(const ApfPsoConfig& config, const std::string& owner);
void validateParams(const ModRrtStarConfig& config, const std::string& owner);
void validateParams(const PathProcessingConfig& config, const std::string& owner);

// The markdown parameter tables of planning/README.md (between its "params:begin" and
// "params:end" markers), generated from the declarations and the defaults of PlannerConfigs{}.
std::string parameterTableMarkdown();

}  // namespace gapf::planning
