#include "gapf/common/param_visitor.hpp"

#include "gapf/common/input_error.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace gapf {

using nlohmann::json;

std::string formatParamNumber(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

double floatAsDecimal(float x) {
  if (!std::isfinite(x)) return x;
  char buf[32];
  for (int digits = 6; digits < 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(x));
    if (std::strtof(buf, nullptr) == x) return std::strtod(buf, nullptr);
  }
  return x;  // 9 significant digits always read back
}

void ParamVisitor::floatNumber(const char* key, float& value, const Range& range, const char* doc) {
  double d = floatAsDecimal(value);
  number(key, d, range, doc);
  value = static_cast<float>(d);
}

std::string Range::requirement() const {
  std::string s;
  const bool has_min = min > -std::numeric_limits<double>::infinity();
  const bool has_max = max < std::numeric_limits<double>::infinity();
  if (has_min && has_max)
    s = "must be in " + std::string(min_open ? "(" : "[") + formatParamNumber(min) + ", " + formatParamNumber(max) + "]";
  else if (has_min) s = std::string("must be ") + (min_open ? "> " : ">= ") + formatParamNumber(min);
  else if (has_max) s = "must be <= " + formatParamNumber(max);
  if (!s.empty() && note != nullptr) s += std::string(" (") + note + ")";
  return s;
}

std::string intervalRequirement(const Range& r) {
  return "must satisfy " + formatParamNumber(r.min) + (r.min_open ? " < " : " <= ") + "min <= max";
}

namespace {

std::string optionList(const std::vector<std::string>& options, const char* quote = "") {
  std::string list;
  for (const auto& o : options) list += (list.empty() ? "" : ", ") + std::string(quote) + o + quote;
  return list;
}

bool isOption(const std::string& value, const std::vector<std::string>& options) {
  for (const auto& o : options)
    if (value == o) return true;
  return false;
}

// Every integer is read as a non-negative integer; only a stronger bound is worth a word.
std::string integerRequirement(const Range& r) {
  return r.min > 0.0 || r.max < std::numeric_limits<double>::infinity() ? r.requirement() : "must be >= 0";
}

}  // namespace

// ---- validator --------------------------------------------------------------------------------

void ParamValidator::fail(const std::string& key, const std::string& why) const {
  throw InputError(owner_ + ": " + prefix_ + key + " " + why);
}

void ParamValidator::number(const char* key, double& value, const Range& range, const char*) {
  if (std::isnan(value) || (std::isinf(value) && !range.infinite_ok)) fail(key, "must be a finite number");
  if (range.bounded() && !range.contains(value)) fail(key, range.requirement());
}
void ParamValidator::integer(const char* key, int& value, const Range& range, const char*) {
  if (value < 0) fail(key, "must be >= 0");
  if (range.bounded() && !range.contains(value)) fail(key, range.requirement());
}
void ParamValidator::count(const char* key, std::uint64_t& value, const Range& range, const char*) {
  if (range.bounded() && !range.contains(static_cast<double>(value))) fail(key, range.requirement());
}
void ParamValidator::choice(const char* key, std::string& value, const std::vector<std::string>& options, const char*) {
  if (!isOption(value, options)) fail(key, "must be one of " + optionList(options) + ", not '" + value + "'");
}
void ParamValidator::optionalNumber(const char* key, std::optional<double>& value, const Range& range, const char* doc) {
  if (value) number(key, *value, range, doc);
}
void ParamValidator::interval(const char* key, double& lo, double& hi, const Range& range, const char*) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && range.contains(lo) && range.contains(hi) && lo <= hi))
    fail(key, intervalRequirement(range));
}
void ParamValidator::perClass(const char* key, std::array<double, 4>& values, const Range& range, const char* doc) {
  for (ObstacleClass c : kAllObstacleClasses)
    number((std::string(key) + "." + std::string(toString(c))).c_str(), values[static_cast<std::size_t>(c)], range, doc);
}
void ParamValidator::object(const char* key, const char*, const std::function<void(ParamVisitor&)>& body) {
  const std::string saved = prefix_;
  prefix_ += std::string(key) + ".";
  body(*this);
  prefix_ = saved;
}

// ---- JSON reader ------------------------------------------------------------------------------

JsonParamReader::JsonParamReader(const json& j, std::string source, std::string path)
    : j_(j), source_(std::move(source)), path_(std::move(path)) {
  if (!j_.is_object()) fail("", "must be an object");
}

std::string JsonParamReader::path(const std::string& key) const {
  if (key.empty()) return path_.empty() ? "(top level)" : path_;
  return path_.empty() ? key : path_ + "." + key;
}

void JsonParamReader::fail(const std::string& key, const std::string& why) const {
  throw InputError(why, {source_, 0, path(key)});
}

const json* JsonParamReader::has(const char* key) {
  seen_.insert(key);
  const auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

double JsonParamReader::finiteNumber(const char* key, const json& v) const {
  if (!v.is_number()) fail(key, "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(key, "must be finite");
  return d;
}

void JsonParamReader::check(const char* key, double value, const Range& range) const {
  if (range.bounded() && !range.contains(value)) fail(key, range.requirement());
}

void JsonParamReader::number(const char* key, double& value, const Range& range, const char*) {
  const json* v = has(key);
  if (v == nullptr) return;
  value = finiteNumber(key, *v);
  check(key, value, range);
}

void JsonParamReader::integer(const char* key, int& value, const Range& range, const char*) {
  const json* v = has(key);
  if (v == nullptr) return;
  if (!v->is_number_integer() || v->get<long long>() < 0 || v->get<long long>() > std::numeric_limits<int>::max())
    fail(key, "must be a non-negative integer");
  value = v->get<int>();
  check(key, value, range);
}

void JsonParamReader::count(const char* key, std::uint64_t& value, const Range& range, const char*) {
  const json* v = has(key);
  if (v == nullptr) return;
  if (!v->is_number_integer() || (v->is_number_integer() && !v->is_number_unsigned() && v->get<long long>() < 0))
    fail(key, "must be a non-negative integer");
  value = v->get<std::uint64_t>();
  check(key, static_cast<double>(value), range);
}

void JsonParamReader::flag(const char* key, bool& value, const char*) {
  const json* v = has(key);
  if (v == nullptr) return;
  if (!v->is_boolean()) fail(key, "must be true or false");
  value = v->get<bool>();
}

void JsonParamReader::choice(const char* key, std::string& value, const std::vector<std::string>& options, const char*) {
  const json* v = has(key);
  if (v == nullptr) return;
  if (!v->is_string()) fail(key, "must be a string");
  const std::string s = v->get<std::string>();
  if (!isOption(s, options)) fail(key, "'" + s + "' is not one of " + optionList(options));
  value = s;
}

void JsonParamReader::text(const char* key, std::string& value, const char*) {
  const json* v = has(key);
  if (v == nullptr) return;
  if (!v->is_string()) fail(key, "must be a string");
  value = v->get<std::string>();
}

void JsonParamReader::optionalNumber(const char* key, std::optional<double>& value, const Range& range, const char*) {
  const json* v = has(key);
  if (v == nullptr) return;
  if (v->is_null()) {
    value.reset();
    return;
  }
  value = finiteNumber(key, *v);
  check(key, *value, range);
}

void JsonParamReader::interval(const char* key, double& lo, double& hi, const Range& range, const char*) {
  const json* v = has(key);
  if (v == nullptr) return;
  if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number()) fail(key, "must be [min, max]");
  const double a = (*v)[0].get<double>(), b = (*v)[1].get<double>();
  if (!(std::isfinite(a) && std::isfinite(b) && range.contains(a) && range.contains(b) && b >= a))
    fail(key, intervalRequirement(range));
  lo = a;
  hi = b;
}

void JsonParamReader::perClass(const char* key, std::array<double, 4>& values, const Range& range, const char*) {
  const json* v = has(key);
  if (v == nullptr) return;
  if (!v->is_object()) fail(key, "must be an object {\"tree\": .., \"pole\": .., \"sign\": .., \"building\": ..}");
  for (auto it = v->begin(); it != v->end(); ++it) {
    const std::string sub = std::string(key) + "." + it.key();
    const auto cls = parseObstacleClass(it.key());
    if (!cls) fail(sub, "is not a class (tree, pole, sign, building)");
    if (!it.value().is_number() || !std::isfinite(it.value().get<double>())) fail(sub, "must be a number");
    const double d = it.value().get<double>();
    if (range.bounded() && !range.contains(d)) fail(sub, range.requirement());
    values[static_cast<std::size_t>(*cls)] = d;
  }
}

void JsonParamReader::object(const char* key, const char*, const std::function<void(ParamVisitor&)>& body) {
  const json* v = has(key);
  if (v == nullptr) return;
  JsonParamReader sub(*v, source_, path(key));
  body(sub);
  sub.rejectUnknown();
}

void JsonParamReader::rejectUnknown(std::initializer_list<const char*> also) const {
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    bool known = seen_.count(it.key()) > 0;
    for (const char* a : also) known = known || it.key() == a;
    if (!known) fail(it.key(), "is not a known field");
  }
}

// ---- JSON writer ------------------------------------------------------------------------------

void JsonParamWriter::optionalNumber(const char* key, std::optional<double>& value, const Range&, const char*) {
  j_[key] = value ? json(*value) : json(nullptr);
}

void JsonParamWriter::perClass(const char* key, std::array<double, 4>& values, const Range&, const char*) {
  json o = json::object();
  for (ObstacleClass c : kAllObstacleClasses) o[std::string(toString(c))] = values[static_cast<std::size_t>(c)];
  j_[key] = o;
}

void JsonParamWriter::object(const char* key, const char*, const std::function<void(ParamVisitor&)>& body) {
  JsonParamWriter w;
  body(w);
  j_[key] = std::move(w.j_);
}

// ---- table ------------------------------------------------------------------------------------

void ParamTableWriter::row(const char* key, const char* type, const std::string& def, const std::string& req, const char* doc) {
  std::string range = req.rfind("must be ", 0) == 0 ? req.substr(8) : req;
  if (range.rfind("must satisfy ", 0) == 0) range = range.substr(13);
  std::string cell;
  for (const char* p = doc; *p != '\0'; ++p) cell += *p == '|' ? std::string("\\|") : std::string(1, *p);  // markdown cell
  out_ << "| `" << prefix_ << key << "` | " << type << " | " << def << " | " << range << " | " << cell << " |\n";
}

void ParamTableWriter::number(const char* key, double& value, const Range& range, const char* doc) {
  row(key, "number", formatParamNumber(value), range.requirement(), doc);
}
void ParamTableWriter::integer(const char* key, int& value, const Range& range, const char* doc) {
  row(key, "integer", std::to_string(value), integerRequirement(range), doc);
}
void ParamTableWriter::count(const char* key, std::uint64_t& value, const Range& range, const char* doc) {
  row(key, "integer", std::to_string(value), integerRequirement(range), doc);
}
void ParamTableWriter::flag(const char* key, bool& value, const char* doc) { row(key, "bool", value ? "true" : "false", "", doc); }
void ParamTableWriter::choice(const char* key, std::string& value, const std::vector<std::string>& options, const char* doc) {
  row(key, "string", "`" + value + "`", "one of " + optionList(options, "`"), doc);
}
void ParamTableWriter::text(const char* key, std::string& value, const char* doc) { row(key, "string", "`" + value + "`", "", doc); }
void ParamTableWriter::optionalNumber(const char* key, std::optional<double>& value, const Range& range, const char* doc) {
  row(key, "number or null", value ? formatParamNumber(*value) : "null", range.requirement(), doc);
}
void ParamTableWriter::interval(const char* key, double& lo, double& hi, const Range& range, const char* doc) {
  row(key, "[min, max]", "[" + formatParamNumber(lo) + ", " + formatParamNumber(hi) + "]", intervalRequirement(range), doc);
}
void ParamTableWriter::perClass(const char* key, std::array<double, 4>& values, const Range& range, const char* doc) {
  std::string def;
  for (ObstacleClass c : kAllObstacleClasses)
    def += (def.empty() ? "" : ", ") + std::string(toString(c)) + " " + formatParamNumber(values[static_cast<std::size_t>(c)]);
  row(key, "per class", def, range.requirement(), doc);
}
void ParamTableWriter::object(const char* key, const char*, const std::function<void(ParamVisitor&)>& body) {
  const std::string saved = prefix_;
  prefix_ += std::string(key) + ".";
  body(*this);
  prefix_ = saved;
}

// ---- README sections --------------------------------------------------------------------------

std::string generatedTableNote(const std::string& source, const std::string& module, const std::string& test) {
  return "<!-- Generated from " + source + " by tests/" + module + "/test_" + test + ".cpp; regenerate with\n"
         "     GAPF_WRITE_PARAM_TABLE=1 build/tests/" + module + "/" + module + "_test_" + test + " -->\n\n";
}

std::string paramTableHeader(const std::string& key_heading) {
  return "| " + key_heading + " | type | default | range | meaning |\n|---|---|---|---|---|\n";
}

std::string readmeSection(const std::string& readme_path, const std::string& begin, const std::string& end,
                          const std::string& generated) {
  std::ifstream in(readme_path, std::ios::binary);
  if (!in) throw std::runtime_error(readme_path + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string readme = ss.str();
  const std::size_t b = readme.find(begin), e = readme.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b)
    throw std::runtime_error(readme_path + ": no " + begin + " ... " + end + " markers");
  const std::string current = readme.substr(b + begin.size(), e - b - begin.size());
  if (current != generated && std::getenv("GAPF_WRITE_PARAM_TABLE") != nullptr) {
    readme.replace(b + begin.size(), e - b - begin.size(), generated);
    std::ofstream(readme_path, std::ios::binary) << readme;
    return generated;
  }
  return current;
}

}  // namespace gapf
