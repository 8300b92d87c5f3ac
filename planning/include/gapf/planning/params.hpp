#pragma once
// Every planner parameter is declared once, in one visitParams() line per field (params.cpp):
// its JSON key, its range and its doc; the default is the struct member's initialiser
// (config.hpp). The same declaration drives the JSON reader and writer (json_adapter.cpp), the
// planners' constructor checks (validateParams) and the parameter table of planning/README.md
// (parameterTableMarkdown, checked by tests/planning/test_param_table.cpp).
//
// Adding a field: the member in config.hpp, one line in that struct's visitParams in params.cpp.
#include "gapf/planning/config.hpp"

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace gapf::planning {

// The values a numeric parameter may take: [min, max], or (min, max] with min_open. `note` is
// appended to the requirement in messages ("must be >= 0 (0: off)").
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  const char* note = nullptr;

  bool contains(double x) const { return (min_open ? x > min : x >= min) && x <= max; }
  bool bounded() const { return min > -std::numeric_limits<double>::infinity() || max < std::numeric_limits<double>::infinity(); }
  // "must be > 0", "must be >= 1", "must be in [0, 1]" (empty when unbounded).
  std::string requirement() const;
};

inline constexpr Range kAnyNumber{};
inline constexpr Range kPositive{0.0, std::numeric_limits<double>::infinity(), true};
inline constexpr Range kNonNegative{0.0};
inline constexpr Range kUnitInterval{0.0, 1.0};
inline constexpr Range kAtLeastOne{1.0};

// One visit per declared field. Implementations: the JSON reader and writer, the validator, the
// doc-table generator. Nested JSON objects ("gapf": {"connect": {...}}) are object() calls; a
// struct whose fields sit in its parent's JSON object (PotentialConfig) is visited inline.
class ParamVisitor {
 public:
  virtual ~ParamVisitor() = default;
  virtual void number(const char* key, double& value, const Range& range, const char* doc) = 0;
  // JSON: a non-negative integer, then `range`.
  virtual void integer(const char* key, int& value, const Range& range, const char* doc) = 0;
  virtual void count(const char* key, std::uint64_t& value, const Range& range, const char* doc) = 0;
  virtual void flag(const char* key, bool& value, const char* doc) = 0;
  virtual void choice(const char* key, std::string& value, const std::vector<std::string>& options, const char* doc) = 0;
  // A [lo, hi] pair, e.g. "k_att_range": [1, 30]: each end in `range` and lo <= hi.
  virtual void interval(const char* key, double& lo, double& hi, const Range& range, const char* doc) = 0;
  virtual void object(const char* key, const char* doc, const std::function<void(ParamVisitor&)>& body) = 0;

  // The declaration syntax of params.cpp: v("step", c.step, kPositive, "doc").
  void operator()(const char* k, double& v, const Range& r, const char* doc) { number(k, v, r, doc); }
  void operator()(const char* k, int& v, const Range& r, const char* doc) { integer(k, v, r, doc); }
  void operator()(const char* k, std::uint64_t& v, const Range& r, const char* doc) { count(k, v, r, doc); }
  void operator()(const char* k, bool& v, const char* doc) { flag(k, v, doc); }
  template <class C>
  void operator()(const char* k, C& sub, const char* doc);
};

void visitParams(ParamVisitor& v, PotentialConfig& c);
void visitParams(ParamVisitor& v, ApfConfig& c);
void visitParams(ParamVisitor& v, RrtConfig& c);
void visitParams(ParamVisitor& v, ConnectConfig& c);
void visitParams(ParamVisitor& v, GapfConfig& c);
void visitParams(ParamVisitor& v, ApfPsoConfig& c);
void visitParams(ParamVisitor& v, ModRrtStarConfig& c);
void visitParams(ParamVisitor& v, PathProcessingConfig& c);

template <class C>
void ParamVisitor::operator()(const char* k, C& sub, const char* doc) {
  object(k, doc, [&sub](ParamVisitor& inner) { visitParams(inner, sub); });
}

// Checks every declared range of `config`; throws std::invalid_argument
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
