#pragma once
// Settings declared once. Each settings struct has one visitParams(ParamVisitor&, Struct&)
// function with one line per field: its key, its range and its doc; the default is the member's
// initialiser. That declaration drives every use of the field:
//   - the JSON reader and writer (JsonParamReader, JsonParamWriter),
//   - the range checks of the constructors and factories (checkParams, an InputError naming the key),
//   - the markdown tables of the READMEs (ParamTableWriter, each checked by a test),
//   - the command-line options (pipeline/src/cli_params.hpp: name, default, range and help).
// planning/src/params.cpp declares the planners' parameters, mapping/src/params.cpp the mapping
// settings (lift, fusion, attitude, srt, resolve, octomap, inflation), detect/src/params.cpp the
// detector's, pipeline/src/run_params.cpp gapf run's and gapf plan's.
#include "gapf/common/obstacle_class.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace gapf {

// The values a numeric parameter may take: [min, max], or (min, max] with min_open. `note` is
// appended to the requirement in messages ("must be >= 0 (0: off)"). Numbers are finite unless
// infinite_ok (then +inf too, where max is inf: a time limit of inf is no limit; JSON has no inf,
// so only a command line can give it).
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  const char* note = nullptr;
  bool infinite_ok = false;

  bool contains(double x) const { return (min_open ? x > min : x >= min) && x <= max; }
  // A value the range admits: not NaN, finite unless infinite_ok, inside [min, max].
  bool admits(double x) const { return !std::isnan(x) && (infinite_ok || std::isfinite(x)) && contains(x); }
  bool bounded() const { return min > -std::numeric_limits<double>::infinity() || max < std::numeric_limits<double>::infinity(); }
  // "must be > 0", "must be >= 1", "must be in [0, 1]" (empty when unbounded).
  std::string requirement() const;
};

inline constexpr Range kAnyNumber{};
inline constexpr Range kPositive{0.0, std::numeric_limits<double>::infinity(), true};
inline constexpr Range kNonNegative{0.0};
inline constexpr Range kUnitInterval{0.0, 1.0};
inline constexpr Range kAtLeastOne{1.0};
inline constexpr Range kFraction{0.0, 1.0, true};  // (0, 1]

// One visit per declared field. Nested JSON objects ("gapf": {"connect": {...}}) are object()
// calls; a struct whose fields sit in its parent's JSON object is visited inline.
class ParamVisitor {
 public:
  virtual ~ParamVisitor() = default;
  virtual void number(const char* key, double& value, const Range& range, const char* doc) = 0;
  // A float field (the detector's thresholds): by default visited as number() with the float's
  // shortest decimal (0.45f as 0.45, so tables, JSON and help show what was written), and the
  // result rounded back to float. Its range must lie inside float's.
  virtual void floatNumber(const char* key, float& value, const Range& range, const char* doc);
  // JSON: a non-negative integer, then `range`.
  virtual void integer(const char* key, int& value, const Range& range, const char* doc) = 0;
  virtual void count(const char* key, std::uint64_t& value, const Range& range, const char* doc) = 0;
  virtual void flag(const char* key, bool& value, const char* doc) = 0;
  virtual void choice(const char* key, std::string& value, const std::vector<std::string>& options, const char* doc) = 0;
  virtual void text(const char* key, std::string& value, const char* doc) = 0;
  // A number that may be absent (JSON null or no key: unset).
  virtual void optionalNumber(const char* key, std::optional<double>& value, const Range& range, const char* doc) = 0;
  // A [lo, hi] pair, e.g. "k_att_range": [1, 30]: each end in `range` and lo <= hi.
  virtual void interval(const char* key, double& lo, double& hi, const Range& range, const char* doc) = 0;
  // One value per obstacle class, indexed by ObstacleClass; JSON {"tree": 8, "building": 10}
  // (the classes not named keep their value).
  virtual void perClass(const char* key, std::array<double, 4>& values, const Range& range, const char* doc) = 0;
  virtual void object(const char* key, const char* doc, const std::function<void(ParamVisitor&)>& body) = 0;

  // The declaration syntax: v("step", c.step, kPositive, "doc").
  void operator()(const char* k, double& v, const Range& r, const char* doc) { number(k, v, r, doc); }
  void operator()(const char* k, float& v, const Range& r, const char* doc) { floatNumber(k, v, r, doc); }
  void operator()(const char* k, int& v, const Range& r, const char* doc) { integer(k, v, r, doc); }
  void operator()(const char* k, std::uint64_t& v, const Range& r, const char* doc) { count(k, v, r, doc); }
  void operator()(const char* k, std::optional<double>& v, const Range& r, const char* doc) { optionalNumber(k, v, r, doc); }
  void operator()(const char* k, std::array<double, 4>& v, const Range& r, const char* doc) { perClass(k, v, r, doc); }
  void operator()(const char* k, bool& v, const char* doc) { flag(k, v, doc); }
  void operator()(const char* k, std::string& v, const char* doc) { text(k, v, doc); }
  // A nested settings struct: an object of its own, visited by its own visitParams (found by ADL).
  template <class C>
  void operator()(const char* k, C& sub, const char* doc) {
    object(k, doc, [&sub](ParamVisitor& inner) { visitParams(inner, sub); });
  }
};

// "%.10g", "inf", "-inf".
std::string formatParamNumber(double x);
// The double of a float's shortest decimal that reads back as the same float (0.45f -> 0.45).
double floatAsDecimal(float x);
// "must satisfy 0 < min <= max".
std::string intervalRequirement(const Range& r);

// Checks each declared range; the first violation throws
// InputError("<owner>: <key> <requirement>"), nested keys dotted ("gapf: connect.range must be >= 0").
class ParamValidator final : public ParamVisitor {
 public:
  explicit ParamValidator(std::string owner) : owner_(std::move(owner)) {}
  void number(const char* key, double& value, const Range& range, const char*) override;
  void integer(const char* key, int& value, const Range& range, const char*) override;
  void count(const char* key, std::uint64_t& value, const Range& range, const char*) override;
  void flag(const char*, bool&, const char*) override {}
  void choice(const char* key, std::string& value, const std::vector<std::string>& options, const char*) override;
  void text(const char*, std::string&, const char*) override {}
  void optionalNumber(const char* key, std::optional<double>& value, const Range& range, const char* doc) override;
  void interval(const char* key, double& lo, double& hi, const Range& range, const char*) override;
  void perClass(const char* key, std::array<double, 4>& values, const Range& range, const char*) override;
  void object(const char* key, const char*, const std::function<void(ParamVisitor&)>& body) override;

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& why) const;
  std::string owner_;
  std::string prefix_;
};

// Every declared range of `c` (visitParams(ParamVisitor&, C&) found by ADL); throws InputError.
template <class C>
void checkParams(const C& c, const std::string& owner) {
  C copy = c;  // the visitor interface is non-const (the reader writes through it)
  ParamValidator v(owner);
  visitParams(v, copy);
}

// Reads the declared fields from one JSON object; absent keys keep their value. Errors are
// InputError(problem, {source, 0, "<path>.<key>"}): "m.json: fusion.outlier_mads: must be > 0".
class JsonParamReader final : public ParamVisitor {
 public:
  // `path`: the object's dotted JSON path ("" at the top level). Fails unless `j` is an object.
  JsonParamReader(const nlohmann::json& j, std::string source, std::string path);
  void number(const char* key, double& value, const Range& range, const char*) override;
  void integer(const char* key, int& value, const Range& range, const char*) override;
  void count(const char* key, std::uint64_t& value, const Range& range, const char*) override;
  void flag(const char* key, bool& value, const char*) override;
  void choice(const char* key, std::string& value, const std::vector<std::string>& options, const char*) override;
  void text(const char* key, std::string& value, const char*) override;
  void optionalNumber(const char* key, std::optional<double>& value, const Range& range, const char*) override;
  void interval(const char* key, double& lo, double& hi, const Range& range, const char*) override;
  void perClass(const char* key, std::array<double, 4>& values, const Range& range, const char*) override;
  void object(const char* key, const char*, const std::function<void(ParamVisitor&)>& body) override;

  // A key of the object that no declaration read and that is not in `also` fails "is not a known
  // field": a misspelt setting must not silently keep its default.
  void rejectUnknown(std::initializer_list<const char*> also = {}) const;
  [[noreturn]] void fail(const std::string& key, const std::string& why) const;
  std::string path(const std::string& key) const;

 private:
  const nlohmann::json* has(const char* key);
  double finiteNumber(const char* key, const nlohmann::json& v) const;
  void check(const char* key, double value, const Range& range) const;
  const nlohmann::json& j_;
  std::string source_, path_;
  std::set<std::string> seen_;
};

// Reads `c`'s declared fields from `j` (an object) and rejects unknown keys.
template <class C>
void readParams(const nlohmann::json& j, const std::string& source, const std::string& path, C& c) {
  JsonParamReader r(j, source, path);
  visitParams(r, c);
  r.rejectUnknown();
}

// Writes the declared fields into one JSON object (optional numbers that are unset as null).
class JsonParamWriter final : public ParamVisitor {
 public:
  void number(const char* key, double& value, const Range&, const char*) override { j_[key] = value; }
  void integer(const char* key, int& value, const Range&, const char*) override { j_[key] = value; }
  void count(const char* key, std::uint64_t& value, const Range&, const char*) override { j_[key] = value; }
  void flag(const char* key, bool& value, const char*) override { j_[key] = value; }
  void choice(const char* key, std::string& value, const std::vector<std::string>&, const char*) override { j_[key] = value; }
  void text(const char* key, std::string& value, const char*) override { j_[key] = value; }
  void optionalNumber(const char* key, std::optional<double>& value, const Range&, const char*) override;
  void interval(const char* key, double& lo, double& hi, const Range&, const char*) override { j_[key] = nlohmann::json::array({lo, hi}); }
  void perClass(const char* key, std::array<double, 4>& values, const Range&, const char*) override;
  void object(const char* key, const char*, const std::function<void(ParamVisitor&)>& body) override;
  nlohmann::json take() { return std::move(j_); }

 private:
  nlohmann::json j_ = nlohmann::json::object();
};

template <class C>
nlohmann::json writeParams(const C& c) {
  C copy = c;
  JsonParamWriter w;
  visitParams(w, copy);
  return w.take();
}

// Rows "| `key` | type | default | range | meaning |" of a README table, keys prefixed.
class ParamTableWriter final : public ParamVisitor {
 public:
  explicit ParamTableWriter(std::string prefix = {}) : prefix_(std::move(prefix)) {}
  void number(const char* key, double& value, const Range& range, const char* doc) override;
  void integer(const char* key, int& value, const Range& range, const char* doc) override;
  void count(const char* key, std::uint64_t& value, const Range& range, const char* doc) override;
  void flag(const char* key, bool& value, const char* doc) override;
  void choice(const char* key, std::string& value, const std::vector<std::string>& options, const char* doc) override;
  void text(const char* key, std::string& value, const char* doc) override;
  void optionalNumber(const char* key, std::optional<double>& value, const Range& range, const char* doc) override;
  void interval(const char* key, double& lo, double& hi, const Range& range, const char* doc) override;
  void perClass(const char* key, std::array<double, 4>& values, const Range& range, const char* doc) override;
  void object(const char* key, const char*, const std::function<void(ParamVisitor&)>& body) override;
  std::string str() const { return out_.str(); }

 private:
  void row(const char* key, const char* type, const std::string& def, const std::string& req, const char* doc);
  std::string prefix_;
  std::ostringstream out_;
};

// The note above a generated README table, and a blank line: where it comes from and the test that
// checks it and rewrites it (tests/<module>/test_<test>.cpp, built as <module>_test_<test>).
std::string generatedTableNote(const std::string& source, const std::string& module, const std::string& test);
// The two header lines of a settings table; `key_heading` heads the key column.
std::string paramTableHeader(const std::string& key_heading);

template <class C>
std::string paramTableRows(const C& c, const std::string& prefix = {}) {
  C copy = c;
  ParamTableWriter t(prefix);
  visitParams(t, copy);
  return t.str();
}

// Replaces the text between `begin` and `end` markers of a README by `generated` when
// GAPF_WRITE_PARAM_TABLE is set (tests call it); returns the current text between the markers,
// or throws std::runtime_error when the file or a marker is missing.
std::string readmeSection(const std::string& readme_path, const std::string& begin, const std::string& end,
                          const std::string& generated);

}  // namespace gapf
