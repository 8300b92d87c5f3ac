// Small text helpers shared by the pipeline's writers (mission exports, the camera track) and by
// file discovery: one definition each, so that the formats escape and quote alike.
#pragma once

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>

namespace gapf::pipeline::text {

inline std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Markup character data and attribute values: XML/KML escape the apostrophe too, HTML text
// (the viewer's title) leaves it as it is.
inline std::string markupEscape(std::string_view s, bool apostrophe) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'':
        if (apostrophe) out += "&apos;";
        else out += c;
        break;
      default: out += c;
    }
  }
  return out;
}
inline std::string xmlEscape(std::string_view s) { return markupEscape(s, true); }
inline std::string htmlEscape(std::string_view s) { return markupEscape(s, false); }

// A CSV field: quoted when it contains a separator, a quote or a line break (RFC 4180).
inline std::string csvField(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// A file name with a video extension (gapf run's inputs: .mp4 .mov .avi .mkv .m4v .mpg .mpeg).
inline bool isVideoName(const std::string& file_name) {
  const auto dot = file_name.rfind('.');
  if (dot == std::string::npos) return false;
  const std::string e = lower(file_name.substr(dot));
  for (const char* v : {".mp4", ".mov", ".avi", ".mkv", ".m4v", ".mpg", ".mpeg"})
    if (e == v) return true;
  return false;
}

}  // namespace gapf::pipeline::text
