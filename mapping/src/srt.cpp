// DJI SRT subtitle telemetry: one tolerant reader for every dialect DJI writes (SPEC "Formats";
// the dialect table and the altitude references are in mapping/README.md "Telemetry").
//
// A file is a sequence of blocks: a block number line, then (usually) an
// "HH:MM:SS,mmm --> HH:MM:SS,mmm" line, then telemetry text up to a blank line. The text is read
// by one small lexer (no std::regex: the fuzz test parses 10^5 files) into three kinds of fields,
// matched anywhere in the block and by case-insensitive name:
//   key: value     [latitude : 41.4] [rel_alt: 1.3 abs_alt: 132.8]  BAROMETER:1.9  Hb:1.9  DiffTime : 33ms
//   KEY (a, b, c)  GPS(149.0251,-20.2533,16)  GPS (8.2, 47.4, 18)  HOME(..)  F.PRY (p°, r°, y°)  G.PRY (..)
//   KEY value      H 45.60m  D 12.34m  (the Phantom 4 / Mavic Mini comma list)
// HTML-like tags (<font ...>) are ignored; so are bytes >= 0x80 after a number (the degree sign in
// UTF-8, Latin-1 or mangled as "Â°").
//
// GPS(a, b, c): older firmware writes longitude, latitude, satellites (an integer); the Matrice
// 300 / 30 write latitude, longitude, altitude with a unit or a decimal point ("0.0M"). The third
// field decides, because a satellite count is never fractional and never carries a unit.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/telemetry.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "text_util.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace gapf::mapping {

namespace {

struct Line {
  std::string_view text;
  int number;  // 1-based
};

// Lines split at "\r\n", "\n" or a lone "\r"; a UTF-8 byte-order mark at the start is dropped.
std::vector<Line> splitAllLines(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<Line> out;
  std::size_t start = 0;
  int number = 1;
  while (start < text.size()) {
    std::size_t end = start;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
    out.push_back({text.substr(start, end - start), number++});
    if (end < text.size() && text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ++end;
    start = end + 1;
  }
  return out;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }

std::string_view trimAll(std::string_view s) {
  while (!s.empty() && (isSpace(s.front()) || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (isSpace(s.back()) || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool isBlank(std::string_view s) { return trimAll(s).empty(); }

std::optional<int> blockNumber(std::string_view s) {
  s = trimAll(s);
  if (s.empty() || s.size() > 9) return std::nullopt;
  int v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

bool isAlpha(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isWord(char c) { return isAlpha(c) || isDigit(c) || c == '_'; }

std::string lowerCopy(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Reads up to `max_digits` digits at s[i]; advances i.
std::optional<int> digits(std::string_view s, std::size_t& i, std::size_t min_digits, std::size_t max_digits) {
  std::size_t n = 0;
  int v = 0;
  while (i < s.size() && isDigit(s[i]) && n < max_digits) {
    v = v * 10 + (s[i] - '0');
    ++i;
    ++n;
  }
  if (n < min_digits) return std::nullopt;
  return v;
}

// "H+:MM:SS[,.]mmm" at the start of s (after spaces): seconds.
std::optional<double> clockTime(std::string_view s) {
  s = trimAll(s);
  std::size_t i = 0;
  auto h = digits(s, i, 1, 6);
  if (!h || i >= s.size() || s[i++] != ':') return std::nullopt;
  auto m = digits(s, i, 1, 2);
  if (!m || i >= s.size() || s[i++] != ':') return std::nullopt;
  auto sec = digits(s, i, 1, 2);
  if (!sec) return std::nullopt;
  double frac = 0.0;
  if (i < s.size() && (s[i] == ',' || s[i] == '.')) {
    ++i;
    std::size_t start = i;
    auto ms = digits(s, i, 1, 3);
    if (!ms) return std::nullopt;
    frac = *ms / std::pow(10.0, static_cast<double>(i - start));
  }
  return *h * 3600.0 + *m * 60.0 + *sec + frac;
}

// The start time of a "HH:MM:SS,mmm --> HH:MM:SS,mmm" line; `has_arrow` says whether the line
// looks like one at all.
std::optional<double> timecodeLine(std::string_view s, bool& has_arrow) {
  const auto arrow = s.find("-->");
  has_arrow = arrow != std::string_view::npos;
  if (!has_arrow) return std::nullopt;
  auto t0 = clockTime(s.substr(0, arrow));
  auto t1 = clockTime(s.substr(arrow + 3));
  if (!t0 || !t1) return std::nullopt;
  return t0;
}

// A date-time "YYYY[-.]M[-.]D H:MM:SS" anywhere in the line, with an optional fraction: ".fff"
// (decimal) or DJI's ",mmm,uuu" (milliseconds, microseconds). Seconds since 1970 (the zone does
// not matter: only differences are used).
std::optional<double> dateTime(std::string_view s) {
  for (std::size_t p = 0; p + 14 <= s.size(); ++p) {
    if (!isDigit(s[p]) || (p > 0 && isDigit(s[p - 1]))) continue;
    std::size_t i = p;
    auto y = digits(s, i, 4, 4);
    if (!y || i >= s.size() || (s[i] != '-' && s[i] != '.')) continue;
    ++i;
    auto mo = digits(s, i, 1, 2);
    if (!mo || i >= s.size() || (s[i] != '-' && s[i] != '.')) continue;
    ++i;
    auto d = digits(s, i, 1, 2);
    if (!d || i >= s.size() || s[i] != ' ') continue;
    while (i < s.size() && s[i] == ' ') ++i;
    auto h = digits(s, i, 1, 2);
    if (!h || i >= s.size() || s[i] != ':') continue;
    ++i;
    auto mi = digits(s, i, 2, 2);
    if (!mi || i >= s.size() || s[i] != ':') continue;
    ++i;
    auto sec = digits(s, i, 2, 2);
    if (!sec || *mo < 1 || *mo > 12 || *d < 1 || *d > 31 || *h > 23 || *mi > 59 || *sec > 60) continue;
    double frac = 0.0;
    if (i + 1 < s.size() && s[i] == '.' && isDigit(s[i + 1])) {
      ++i;
      const std::size_t start = i;
      auto f = digits(s, i, 1, 9);
      frac = *f / std::pow(10.0, static_cast<double>(i - start));
    } else if (i + 1 < s.size() && s[i] == ',' && isDigit(s[i + 1])) {
      ++i;
      auto ms = digits(s, i, 1, 3);
      frac = *ms / 1000.0;
      if (i + 1 < s.size() && s[i] == ',' && isDigit(s[i + 1])) {
        ++i;
        auto us = digits(s, i, 1, 3);
        frac += *us / 1e6;
      }
    }
    const long long days = detail::daysFromCivil(*y, static_cast<unsigned>(*mo), static_cast<unsigned>(*d));
    return static_cast<double>(days) * 86400.0 + *h * 3600.0 + *mi * 60.0 + *sec + frac;
  }
  return std::nullopt;
}

// ---- the field lexer ----------------------------------------------------------------------------

struct Field {
  std::string key;  // lower case
  std::string_view value;
  int line;
};
struct Group {
  std::string key;  // lower case
  std::vector<std::string_view> args;
  int line;
};

struct Fields {
  std::vector<Field> values;  // key: value and KEY value, first occurrence wins on lookup
  std::vector<Group> groups;  // KEY (a, b, ...)

  const Field* value(std::initializer_list<const char*> keys) const {
    for (const char* k : keys)
      for (const auto& f : values)
        if (f.key == k) return &f;
    return nullptr;
  }
  const Group* group(std::initializer_list<const char*> keys) const {
    for (const char* k : keys)
      for (const auto& g : groups)
        if (g.key == k) return &g;
    return nullptr;
  }
};

bool startsNumberOrNa(std::string_view s) {
  if (s.empty()) return false;
  const char c = s.front();
  if (isDigit(c) || c == '-' || c == '+' || c == '.') return true;
  return s.size() >= 3 && (s[0] == 'n' || s[0] == 'N') && s[1] == '/' && (s[2] == 'a' || s[2] == 'A');
}

void lexLine(std::string_view s, int line_no, Fields& out) {
  const std::size_t n = s.size();
  std::size_t i = 0;
  bool open_bracket = false;  // after a '[' without its ']' (a line cut off): values are dropped
  while (i < n) {
    const char c = s[i];
    if (c == '[') open_bracket = s.find(']', i) == std::string_view::npos;
    if (c == '<') {  // a tag: <font size="28"> ... </font>
      const auto close = s.find('>', i);
      i = close == std::string_view::npos ? n : close + 1;
      continue;
    }
    if (!(isAlpha(c) || c == '_') || (i > 0 && (isWord(s[i - 1]) || s[i - 1] == '.'))) {
      ++i;
      continue;
    }
    const std::size_t start = i;
    while (i < n && (isWord(s[i]) || (s[i] == '.' && i + 1 < n && isAlpha(s[i + 1])))) ++i;
    const std::string key = lowerCopy(s.substr(start, i - start));
    std::size_t j = i;
    while (j < n && isSpace(s[j])) ++j;
    if (j < n && s[j] == '(') {
      const auto close = s.find(')', j);
      if (close == std::string_view::npos) break;  // "GPS (8.2091, 4": cut off, not a value
      const std::size_t end = close;
      Group g{key, {}, line_no};
      std::size_t a = j + 1;
      while (true) {
        const auto comma = s.find(',', a);
        const std::size_t stop = comma == std::string_view::npos || comma > end ? end : comma;
        g.args.push_back(trimAll(s.substr(a, stop - a)));
        if (stop == end) break;
        a = stop + 1;
      }
      out.groups.push_back(std::move(g));
      i = close + 1;
      continue;
    }
    if (j < n && s[j] == ':') {
      ++j;
      while (j < n && isSpace(s[j])) ++j;
      std::size_t v = j;
      while (v < n && !isSpace(s[v]) && s[v] != ']' && s[v] != '[' && s[v] != ',' && s[v] != '<') ++v;
      std::string_view value = s.substr(j, v - j);
      if (value.find(':') != std::string_view::npos) {  // "EV: Fnum:2.2": EV has no value
        out.values.push_back({key, {}, line_no});
        i = j;
        continue;
      }
      if (!open_bracket) out.values.push_back({key, value, line_no});
      i = v;
      continue;
    }
    if (j > i && j < n && startsNumberOrNa(s.substr(j))) {  // "H 45.60m"
      std::size_t v = j;
      while (v < n && !isSpace(s[v]) && s[v] != ']' && s[v] != '[' && s[v] != ',' && s[v] != '<') ++v;
      out.values.push_back({key, s.substr(j, v - j), line_no});
      i = v;
      continue;
    }
  }
}

// ---- values -------------------------------------------------------------------------------------

// A block whose own fields are broken (a value that is not a number, out of range, a malformed
// time line): skipped like an N/A block (SrtConfig::skip_bad_blocks), fatal otherwise.
struct BadBlock : InputError {
  using InputError::InputError;
};

enum class Unit { Degree, Metre, Milliseconds };

struct Num {
  bool na = false;  // N/A
  double v = 0.0;
};

// A number with an optional unit: degrees (any bytes >= 0x80 after it: the degree sign in any
// encoding), metres ("m", "M"), milliseconds ("ms"). "N/A" gives na. Anything else throws.
Num number(std::string_view raw, Unit unit, const std::string& source, int line, const char* what) {
  std::string_view s = trimAll(raw);
  if (s.size() == 3 && (s[0] == 'n' || s[0] == 'N') && s[1] == '/' && (s[2] == 'a' || s[2] == 'A')) return {true, 0.0};
  std::string_view body = s;
  if (!body.empty() && body.front() == '+') body.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(body.data(), body.data() + body.size(), v);
  bool ok = ec == std::errc() && ptr != body.data() && std::isfinite(v);
  if (ok) {
    std::string_view rest = trimAll(body.substr(static_cast<std::size_t>(ptr - body.data())));
    switch (unit) {
      case Unit::Degree:
        ok = std::all_of(rest.begin(), rest.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x80; });
        break;
      case Unit::Metre:
        ok = rest.empty() || rest == "m" || rest == "M";
        break;
      case Unit::Milliseconds:
        ok = rest.empty() || rest == "ms";
        break;
    }
  }
  if (!ok)
    throw BadBlock(std::string(what) + " is not a finite number: \"" +
                                std::string(s.substr(0, 40)) + "\"", {source, line, ""});
  return {false, v};
}

bool hasUnitOrPoint(std::string_view s) {
  s = trimAll(s);
  return s.find('.') != std::string_view::npos || (!s.empty() && (s.back() == 'm' || s.back() == 'M'));
}

// ---- blocks -------------------------------------------------------------------------------------

struct RawBlock {
  int number = 0;
  int line = 0;
  std::vector<Line> lines;  // after the number line
  bool last = false;
};

// The result of reading one block.
struct BlockPose {
  bool usable = false;
  std::string reason;  // when not usable
  std::optional<double> timecode, date, diff_ms;
  double lat = 0, lon = 0;
  std::optional<double> alt;
  const char* alt_field = "";
  AltitudeRef alt_ref = AltitudeRef::RelativeToHome;
  std::optional<double> g_yaw, g_pitch, g_roll, f_yaw;
  std::optional<Geodetic> home;
  std::string dialect;
};

std::optional<double> optNumber(const Field* f, Unit u, const std::string& source, const char* what) {
  if (!f) return std::nullopt;
  const Num n = number(f->value, u, source, f->line, what);
  if (n.na) return std::nullopt;
  return n.v;
}

std::optional<double> optArg(const Group* g, std::size_t k, Unit u, const std::string& source, const char* what) {
  if (!g || g->args.size() <= k) return std::nullopt;
  const Num n = number(g->args[k], u, source, g->line, what);
  if (n.na) return std::nullopt;
  return n.v;
}

BlockPose readBlock(const RawBlock& b, const std::string& source, const SrtConfig& cfg) {
  BlockPose out;
  std::size_t first_text = 0;
  if (!b.lines.empty()) {
    bool arrow = false;
    out.timecode = timecodeLine(b.lines[0].text, arrow);
    if (arrow && !out.timecode)
      throw BadBlock("block " + std::to_string(b.number) +
                                  ": expected 'HH:MM:SS,mmm --> HH:MM:SS,mmm', got \"" +
                                  std::string(trimAll(b.lines[0].text).substr(0, 60)) + "\"", {source, b.lines[0].number, ""});
    if (!arrow && clockTime(b.lines[0].text) && b.lines[0].text.find(':') < 4)
      throw BadBlock("block " + std::to_string(b.number) +
                                  ": expected 'HH:MM:SS,mmm --> HH:MM:SS,mmm', got \"" +
                                  std::string(trimAll(b.lines[0].text).substr(0, 60)) + "\"", {source, b.lines[0].number, ""});
    if (out.timecode) first_text = 1;
  }
  Fields f;
  for (std::size_t k = first_text; k < b.lines.size(); ++k) {
    lexLine(b.lines[k].text, b.lines[k].number, f);
    if (!out.date) out.date = dateTime(b.lines[k].text);
  }
  out.diff_ms = optNumber(f.value({"difftime"}), Unit::Milliseconds, source, "DiffTime");

  // Position.
  const Field* f_lat = f.value({"latitude", "lat"});
  const Field* f_lon = f.value({"longitude", "longtitude", "lon", "lng"});
  const Group* gps = f.group({"gps", "rtk"});
  bool lat_first = false;  // GPS(lat, lon, altM): Matrice 300 / 30
  std::optional<Num> lat, lon;
  std::string pos_dialect;
  if (f_lat && f_lon) {
    lat = number(f_lat->value, Unit::Degree, source, f_lat->line, "latitude");
    lon = number(f_lon->value, Unit::Degree, source, f_lon->line, "longitude");
    pos_dialect = f.value({"longtitude"}) ? "bracket, Mavic 2 ([latitude : ..] [longtitude : ..])"
                                          : "bracket ([latitude: ..] [longitude: ..])";
  } else if (gps && gps->args.size() >= 2) {
    lat_first = gps->args.size() >= 3 && hasUnitOrPoint(gps->args[2]);
    const Num a = number(gps->args[0], Unit::Degree, source, gps->line, lat_first ? "GPS latitude" : "GPS longitude");
    const Num c = number(gps->args[1], Unit::Degree, source, gps->line, lat_first ? "GPS longitude" : "GPS latitude");
    lat = lat_first ? a : c;
    lon = lat_first ? c : a;
    pos_dialect = lat_first ? "Matrice 300 / 30 (GPS(lat, lon, altM))" : "GPS(lon, lat, satellites)";
  }
  if (!lat || !lon) {
    out.reason = f_lat || f_lon ? "half a position (latitude or longitude missing)" : "no GPS position";
    return out;
  }
  if (lat->na || lon->na) {
    if (!cfg.skip_no_fix)
      throw InputError("block " + std::to_string(b.number) + " has no GPS fix (N/A)", {source, b.line, ""});
    out.reason = "position N/A (no GPS fix)";
    return out;
  }
  if (lat->v == 0.0 && lon->v == 0.0) {  // DJI writes 0, 0 before the first GPS fix
    if (!cfg.skip_no_fix)
      throw InputError("block " + std::to_string(b.number) + " has no GPS fix (0, 0)", {source, b.line, ""});
    out.reason = "position 0, 0 (no GPS fix)";
    return out;
  }
  if (std::abs(lat->v) > 90.0 || std::abs(lon->v) > 180.0)
    throw BadBlock("block " + std::to_string(b.number) + ": latitude " +
                                std::to_string(lat->v) + " / longitude " + std::to_string(lon->v) + " out of range", {source, b.line, ""});
  out.lat = lat->v;
  out.lon = lon->v;

  // HOME(lon, lat[, alt m]) — latitude first when the block's GPS is.
  if (const Group* home = f.group({"home"}); home && home->args.size() >= 2) {
    const Num a = number(home->args[0], Unit::Degree, source, home->line, "HOME");
    const Num c = number(home->args[1], Unit::Degree, source, home->line, "HOME");
    if (!a.na && !c.na && !(a.v == 0.0 && c.v == 0.0)) {
      Geodetic h;
      h.lat_deg = lat_first ? a.v : c.v;
      h.lon_deg = lat_first ? c.v : a.v;
      if (std::abs(h.lat_deg) > 90.0 || std::abs(h.lon_deg) > 180.0)
        throw BadBlock("block " + std::to_string(b.number) + ": HOME latitude / longitude out of range", {source, home->line, ""});
      out.home = h;
    }
  }

  // Altitude, heights above take-off first (mapping/README.md "Altitude references").
  const bool mavic2_keys = f.value({"longtitude"}) != nullptr;  // Mavic 2 firmware: [altitude:] above sea level
  auto pick = [&](std::optional<double> v, const char* field, AltitudeRef ref) {
    if (out.alt || !v) return;
    out.alt = v;
    out.alt_field = field;
    out.alt_ref = ref;
  };
  const Field* h_space = nullptr;
  for (const auto& v : f.values)
    if (v.key == "h") {
      h_space = &v;
      break;
    }
  const Group* baro_group = f.group({"barometer"});
  pick(optNumber(f.value({"rel_alt"}), Unit::Metre, source, "rel_alt"), "rel_alt", AltitudeRef::RelativeToHome);
  pick(optNumber(h_space, Unit::Metre, source, "H"), "H", AltitudeRef::RelativeToHome);
  pick(optNumber(f.value({"barometer"}), Unit::Metre, source, "BAROMETER"), "BAROMETER", AltitudeRef::RelativeToHome);
  pick(optArg(baro_group, 0, Unit::Metre, source, "BAROMETER"), "BAROMETER", AltitudeRef::RelativeToHome);
  pick(optNumber(f.value({"hb"}), Unit::Metre, source, "Hb"), "Hb", AltitudeRef::RelativeToHome);
  const auto altitude = optNumber(f.value({"altitude"}), Unit::Metre, source, "altitude");
  if (!mavic2_keys) pick(altitude, "altitude", AltitudeRef::RelativeToHome);
  pick(optNumber(f.value({"abs_alt"}), Unit::Metre, source, "abs_alt"), "abs_alt", AltitudeRef::Absolute);
  if (mavic2_keys) pick(altitude, "altitude", AltitudeRef::Absolute);
  if (lat_first) pick(optArg(gps, 2, Unit::Metre, source, "GPS altitude"), "GPS", AltitudeRef::Absolute);
  // Beyond 1,000 km up or down an altitude is a corrupt number, not a flight (1e308 printed as a
  // 300-digit coordinate): the block is damaged.
  if (out.alt && !(std::abs(*out.alt) <= 1e6))
    throw BadBlock("block " + std::to_string(b.number) + ": " + out.alt_field + " " + [&] {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", *out.alt);
      return std::string(buf);
    }() + " m out of range [-1e6, 1e6]", {source, b.line, ""});

  // Attitude: gimbal [gb_*] or G.PRY (pitch, roll, yaw); aircraft F.PRY.
  out.g_yaw = optNumber(f.value({"gb_yaw"}), Unit::Degree, source, "gb_yaw");
  out.g_pitch = optNumber(f.value({"gb_pitch"}), Unit::Degree, source, "gb_pitch");
  out.g_roll = optNumber(f.value({"gb_roll"}), Unit::Degree, source, "gb_roll");
  if (const Group* g = f.group({"g.pry"}); g && g->args.size() >= 3) {
    if (!out.g_pitch) out.g_pitch = optArg(g, 0, Unit::Degree, source, "G.PRY pitch");
    if (!out.g_roll) out.g_roll = optArg(g, 1, Unit::Degree, source, "G.PRY roll");
    if (!out.g_yaw) out.g_yaw = optArg(g, 2, Unit::Degree, source, "G.PRY yaw");
  }
  if (const Group* g = f.group({"f.pry"}); g && g->args.size() >= 3) out.f_yaw = optArg(g, 2, Unit::Degree, source, "F.PRY yaw");
  if (out.g_pitch && (*out.g_pitch < -90.0 || *out.g_pitch > 90.0))
    throw BadBlock("block " + std::to_string(b.number) + ": gimbal pitch " +
                                std::to_string(*out.g_pitch) + " out of range [-90, 90]", {source, b.line, ""});

  out.dialect = pos_dialect;
  const std::string alt_field = out.alt_field;
  if (gps && !lat_first && pos_dialect.rfind("GPS", 0) == 0) {
    if (alt_field == "H") out.dialect = "Phantom 4 / Mavic Mini (GPS (lon, lat, sats), H ..m)";
    else if (alt_field == "BAROMETER" || alt_field == "Hb") out.dialect = "old Phantom / Mavic Pro (GPS(lon,lat,sats), " + alt_field + ")";
  }
  if (!out.timecode && out.date) out.dialect += ", no timecode line (time from the date line)";
  out.usable = true;
  return out;
}

std::vector<RawBlock> splitBlocks(const std::vector<Line>& lines, const std::string& source) {
  std::vector<RawBlock> blocks;
  std::size_t i = 0;
  const std::size_t n = lines.size();
  while (true) {
    while (i < n && isBlank(lines[i].text)) ++i;
    if (i >= n) break;
    auto number = blockNumber(lines[i].text);
    if (!number)
      throw InputError("expected a subtitle block number, got \"" +
                                  std::string(trimAll(lines[i].text).substr(0, 60)) + "\"", {source, lines[i].number, ""});
    RawBlock b;
    b.number = *number;
    b.line = lines[i].number;
    ++i;
    while (i < n && !isBlank(lines[i].text)) b.lines.push_back(lines[i++]);
    blocks.push_back(std::move(b));
  }
  if (!blocks.empty()) blocks.back().last = true;
  return blocks;
}

}  // namespace

TelemetryTrack parseSrt(std::string_view text, std::string_view source_view, const SrtConfig& cfg) {
  const std::string source(source_view);
  const auto lines = splitAllLines(text);
  if (std::all_of(lines.begin(), lines.end(), [](const Line& l) { return isBlank(l.text); }))
    throw InputError("empty SRT file (no subtitle blocks)", {source, 1, ""});
  if (cfg.altitude_m && !std::isfinite(*cfg.altitude_m))
    throw InputError("--altitude must be a finite number of metres");
  const auto blocks = splitBlocks(lines, source);

  TelemetryInfo info;
  info.format = "DJI SRT";
  info.blocks_total = static_cast<int>(blocks.size());
  std::vector<std::pair<const RawBlock*, BlockPose>> good;
  auto skip = [&](const RawBlock& b, const std::string& reason, std::optional<double> t) {
    info.skipped.push_back({b.number, b.line, t, reason});
  };
  for (const RawBlock& b : blocks) {
    BlockPose bp;
    try {
      bp = readBlock(b, source, cfg);
    } catch (const BadBlock& e) {
      if (b.last && cfg.allow_truncated_last_block) skip(b, std::string("cut off (the file ends mid-block): ") + e.what(), std::nullopt);
      else if (cfg.skip_bad_blocks) skip(b, e.what(), std::nullopt);
      else throw;
      continue;
    }
    if (!bp.usable) {
      if (b.last && !cfg.allow_truncated_last_block && bp.reason.find("N/A") == std::string::npos &&
          bp.reason.find("0, 0") == std::string::npos)
        throw InputError("block " + std::to_string(b.number) + " has " + bp.reason +
                                    ": the file is cut off mid-block", {source, b.line, ""});
      skip(b, bp.reason, bp.timecode);
      continue;
    }
    good.emplace_back(&b, std::move(bp));
  }
  if (good.empty()) {
    std::string first;
    if (!info.skipped.empty())
      first = " (first: block " + std::to_string(info.skipped.front().number) + ": " + info.skipped.front().reason + ")";
    throw InputError("no block has a GPS position ([latitude: ..] [longitude: ..] or GPS(..)): " +
                                std::to_string(blocks.size()) + " blocks" + first, {source, blocks.empty() ? 1 : blocks.front().line, ""});
  }

  // Altitude: the file's, unless --altitude; fatal when no block has one.
  const bool any_alt = std::any_of(good.begin(), good.end(), [](const auto& g) { return g.second.alt.has_value(); });
  if (!any_alt && !cfg.altitude_m)
    throw InputError("the blocks have GPS positions but no altitude ([rel_alt:], [altitude:], H ..m, "
                                "BAROMETER:, Hb:); give the height above the ground with --altitude M", {source, good.front().first->line, ""});
  // Time: the timecode line, else the date line (Mavic 2 style), else the sum of DiffTime.
  const BlockPose& first = good.front().second;
  info.time_source = first.timecode ? "timecode" : first.date ? "date line" : first.diff_ms ? "DiffTime" : "none";
  info.dialect = first.dialect;
  // The altitude field and reference: the first block's that has one.
  const auto with_alt = std::find_if(good.begin(), good.end(), [](const auto& g) { return g.second.alt.has_value(); });
  info.altitude_field = cfg.altitude_m ? "--altitude" : with_alt->second.alt_field;
  info.altitude_ref = cfg.altitude_m ? AltitudeRef::RelativeToHome : with_alt->second.alt_ref;

  std::vector<FramePose> poses;
  std::optional<Geodetic> home;
  const double date0 = first.date.value_or(0.0);
  double diff_sum = 0.0;
  for (auto& [b, bp] : good) {
    if (bp.diff_ms) diff_sum += *bp.diff_ms / 1000.0;
    std::optional<double> t;
    if (info.time_source == "timecode") t = bp.timecode;
    else if (info.time_source == "date line") t = bp.date ? std::optional<double>(*bp.date - date0) : std::nullopt;
    else if (info.time_source == "DiffTime") t = poses.empty() ? 0.0 : diff_sum - *first.diff_ms / 1000.0;
    else t = static_cast<double>(b->number);
    if (!t) {
      skip(*b, "no " + info.time_source + " (other blocks have one)", std::nullopt);
      continue;
    }
    if (!cfg.altitude_m && (!bp.alt || bp.alt_ref != info.altitude_ref)) {
      skip(*b, bp.alt ? std::string("altitude of another reference (") + bp.alt_field + ")" : "no altitude", t);
      continue;
    }
    Geodetic g;
    g.lat_deg = bp.lat;
    g.lon_deg = bp.lon;
    g.alt_m = cfg.altitude_m ? *cfg.altitude_m : *bp.alt;
    g.alt_ref = info.altitude_ref;
    FramePose p;
    p.index = b->number;
    p.t = *t;
    p.geodetic = g;
    p.source_line = b->line;
    if (bp.g_yaw) p.heading_source = AngleSource::Gimbal;
    else if (bp.f_yaw) p.heading_source = AngleSource::Aircraft;
    else if (cfg.defaults.given) p.heading_source = AngleSource::Given;
    p.heading_deg = bp.g_yaw ? *bp.g_yaw : bp.f_yaw ? *bp.f_yaw : cfg.defaults.heading_deg;
    p.heading_deg = std::fmod(p.heading_deg, 360.0);
    if (p.heading_deg < 0.0) p.heading_deg += 360.0;
    p.heading_from_telemetry = p.heading_source != AngleSource::Default;
    const AngleSource fallback = cfg.defaults.given ? AngleSource::Given : AngleSource::Default;
    p.pitch_source = bp.g_pitch ? AngleSource::Gimbal : fallback;
    p.pitch_deg = bp.g_pitch.value_or(cfg.defaults.pitch_deg);
    p.pitch_from_telemetry = bp.g_pitch.has_value() || cfg.defaults.given;
    p.roll_source = bp.g_roll ? AngleSource::Gimbal : fallback;
    p.roll_deg = bp.g_roll.value_or(cfg.defaults.roll_deg);
    if (!home && bp.home) home = bp.home;
    poses.push_back(std::move(p));
  }
  if (info.time_source == "date line") {
    // DJI repeats a date now and then; like the reference reader, the first of two equal dates is
    // moved half-way back to its predecessor's.
    for (std::size_t k = 1; k + 1 < poses.size(); ++k)
      if (poses[k].t == poses[k + 1].t) poses[k].t -= (poses[k].t - poses[k - 1].t) / 2.0;
  }
  std::sort(info.skipped.begin(), info.skipped.end(),
            [](const SkippedBlock& a, const SkippedBlock& b) { return a.line < b.line; });
  if (poses.empty())
    throw InputError("no block has both a GPS position and " +
                                (info.time_source == "none" ? std::string("an altitude") : "a " + info.time_source), {source, good.front().first->line, ""});
  if (!info.skipped.empty()) {
    std::string list;
    for (std::size_t k = 0; k < info.skipped.size() && k < 5; ++k)
      list += (k ? ", " : "") + std::to_string(info.skipped[k].number);
    log::warn("{}: {} of {} blocks skipped (blocks {}{}; first at line {}: {}); their frames get poses interpolated "
              "between the good neighbours",
              source, info.skipped.size(), info.blocks_total, list, info.skipped.size() > 5 ? ", ..." : "",
              info.skipped.front().line, info.skipped.front().reason);
  }
  const bool has_time = info.time_source != "none";
  TelemetryTrack track(source, std::move(poses), has_time);
  track.home = home;
  track.info = std::move(info);
  return track;
}

TelemetryTrack loadSrt(const std::filesystem::path& path, const SrtConfig& cfg) {
  const std::string text = readFile(path, "SRT file");
  return parseSrt(text, path.string(), cfg);
}

}  // namespace gapf::mapping
