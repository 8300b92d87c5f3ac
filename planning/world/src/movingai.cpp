#include "gapf/world/movingai.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/input_error.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <system_error>

namespace gapf::world {
namespace fs = std::filesystem;

namespace {

// Splits the text into lines (LF or CRLF) and lines into whitespace-separated tokens, keeping
// 1-based line numbers for error messages.
class LineReader {
 public:
  LineReader(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  // Next line (without its end of line); false at the end of the text.
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const size_t end = text_.find('\n', pos_);
    const size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
    ++line_no_;
    return true;
  }

  int lineNumber() const { return line_no_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(what, {source_, line_no_, ""});
  }

 private:
  std::string_view text_;
  const std::string& source_;
  size_t pos_ = 0;
  int line_no_ = 0;
};

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

bool isBlank(std::string_view line) { return tokens(line).empty(); }

int parseInt(const LineReader& r, std::string_view token, const char* what) {
  int v = 0;
  const auto res = std::from_chars(token.data(), token.data() + token.size(), v);
  if (res.ec == std::errc::result_out_of_range)
    r.fail(std::string(what) + " '" + std::string(token) + "' is out of range");
  if (res.ec != std::errc() || res.ptr != token.data() + token.size())
    r.fail(std::string(what) + " '" + std::string(token) + "' is not an integer");
  return v;
}

double parseDouble(const LineReader& r, std::string_view token, const char* what) {
  double v = 0.0;
  const auto res = std::from_chars(token.data(), token.data() + token.size(), v);
  if (res.ec != std::errc() || res.ptr != token.data() + token.size() || !std::isfinite(v))
    r.fail(std::string(what) + " '" + std::string(token) + "' is not a finite number");
  return v;
}

std::string readExisting(const fs::path& path, const char* kind) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(std::string(kind) + " does not exist", {path.string(), 0, ""});
  if (fs::is_directory(path, ec)) throw InputError(std::string(kind) + " is a directory, expected a file", {path.string(), 0, ""});
  return gapf::readFile(path);
}

}  // namespace

MovingAiMap parseMovingAiMap(std::string_view text, const std::string& source) {
  LineReader r(text, source);
  std::string_view line;
  if (!r.next(line)) throw InputError("empty file, expected header 'voxel X Y Z'", {source, 1, ""});
  {
    const auto t = tokens(line);
    if (t.empty() || t[0] != "voxel") r.fail("expected header 'voxel X Y Z'");
    if (t.size() != 4) r.fail("header 'voxel X Y Z' needs exactly three sizes, got " + std::to_string(t.size() - 1));
  }
  MovingAiMap map;
  {
    const auto t = tokens(line);
    const char* names[3] = {"size X", "size Y", "size Z"};
    for (int a = 0; a < 3; ++a) {
      map.size[a] = parseInt(r, t[static_cast<size_t>(a) + 1], names[a]);
      if (map.size[a] <= 0 || map.size[a] > kMovingAiMaxSize)
        r.fail(std::string(names[a]) + " " + std::to_string(map.size[a]) + " must be in 1.." +
               std::to_string(kMovingAiMaxSize));
    }
  }
  while (r.next(line)) {
    const auto t = tokens(line);
    if (t.empty()) continue;  // blank lines (e.g. a trailing one) carry nothing
    if (t.size() < 3) r.fail("truncated line: expected 'x y z', got " + std::to_string(t.size()) + " value(s)");
    if (t.size() > 3) r.fail("expected 'x y z', got " + std::to_string(t.size()) + " values");
    Eigen::Vector3i v;
    v.x() = parseInt(r, t[0], "x");
    v.y() = parseInt(r, t[1], "y");
    v.z() = parseInt(r, t[2], "z");
    if ((v.array() < 0).any() || (v.array() >= map.size.array()).any())
      r.fail("voxel (" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) +
             ") is outside the declared size " + std::to_string(map.size.x()) + " x " +
             std::to_string(map.size.y()) + " x " + std::to_string(map.size.z()));
    map.blocked.push_back(v);
  }
  return map;
}

MovingAiMap loadMovingAiMap(const fs::path& map3d) {
  return parseMovingAiMap(readExisting(map3d, "Moving AI map"), map3d.string());
}

MovingAiScenarioFile parseMovingAiScenario(std::string_view text, const std::string& source) {
  LineReader r(text, source);
  std::string_view line;
  MovingAiScenarioFile scen;
  if (!r.next(line)) throw InputError("empty file, expected 'version 1'", {source, 1, ""});
  {
    const auto t = tokens(line);
    if (t.size() != 2 || t[0] != "version") r.fail("expected 'version 1'");
    scen.version = parseInt(r, t[1], "version");
    if (scen.version != 1) r.fail("unsupported version " + std::to_string(scen.version) + " (only version 1 is known)");
  }
  if (!r.next(line) || isBlank(line)) {
    if (r.lineNumber() < 2) throw InputError("missing the map file name", {source, 2, ""});
    r.fail("missing the map file name");
  }
  {
    const auto t = tokens(line);
    if (t.size() != 1) r.fail("expected the map file name alone on the line, got " + std::to_string(t.size()) + " values");
    scen.map_file = std::string(t[0]);
  }
  while (r.next(line)) {
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t.size() < 8)
      r.fail("truncated line: expected 'sx sy sz gx gy gz optimal_length ratio', got " + std::to_string(t.size()) +
             " value(s)");
    if (t.size() > 8) r.fail("expected 8 values 'sx sy sz gx gy gz optimal_length ratio', got " + std::to_string(t.size()));
    MovingAiProblem p;
    p.map_name = scen.map_file;
    const char* names[6] = {"sx", "sy", "sz", "gx", "gy", "gz"};
    for (int a = 0; a < 3; ++a) {
      p.start[a] = parseInt(r, t[static_cast<size_t>(a)], names[a]);
      p.goal[a] = parseInt(r, t[static_cast<size_t>(a) + 3], names[a + 3]);
    }
    if ((p.start.array() < 0).any() || (p.goal.array() < 0).any()) r.fail("negative voxel coordinate");
    p.optimal_length = parseDouble(r, t[6], "optimal_length");
    p.ratio = parseDouble(r, t[7], "ratio");
    if (p.optimal_length < 0.0) r.fail("optimal_length must not be negative");
    scen.problems.push_back(std::move(p));
  }
  return scen;
}

MovingAiScenarioFile loadMovingAiScenario(const fs::path& scen3d) {
  return parseMovingAiScenario(readExisting(scen3d, "Moving AI scenario"), scen3d.string());
}

fs::path movingAiMapPath(const fs::path& scen3d, const MovingAiScenarioFile& scenario) {
  const fs::path map(scenario.map_file);
  if (map.is_absolute()) return map;
  return scen3d.parent_path() / map;
}

Vec3 voxelCentre(const Eigen::Vector3i& index, double resolution) {
  return (index.cast<double>().array() + 0.5) * resolution;
}

Eigen::Vector3i voxelIndexOf(const Vec3& p_W, double resolution) {
  const double inv = 1.0 / resolution;
  return Eigen::Vector3i(static_cast<int>(std::floor(p_W.x() * inv)), static_cast<int>(std::floor(p_W.y() * inv)),
                         static_cast<int>(std::floor(p_W.z() * inv)));
}

}  // namespace gapf::world
