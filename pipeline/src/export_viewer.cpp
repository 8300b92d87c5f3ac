// The self-contained HTML 3D viewer: pipeline/viewer/template/viewer.html with three.js (vendored,
// compiled in through gapf::viewer_assets) and the path document inlined. The modules are handed
// to the page's import map as base64 data: URLs, so the page loads from file:// and fetches
// nothing.
#include "gapf/pipeline/export.hpp"
#include "gapf/viewer/assets.hpp"
#include "text_format.hpp"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace gapf::pipeline {
namespace {

std::string base64(std::string_view in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

using text::htmlEscape;

// JSON inside <script type="application/json">: no '<' may appear raw (a "</script>" in a name
// would end the element), and '<' only occurs inside strings, where \u003c is the same text.
std::string scriptSafeJson(const nlohmann::json& j) {
  const std::string raw = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(raw.size());
  for (char c : raw) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

// One pass over the template, so that a substituted text (a scenario called "@GAPF_TITLE@") is
// never scanned again.
std::string fillTemplate(std::string_view tpl, const std::vector<std::pair<std::string, std::string>>& values) {
  std::string out;
  size_t pos = 0;
  std::vector<bool> used(values.size(), false);
  while (pos < tpl.size()) {
    const size_t at = tpl.find("@GAPF_", pos);
    if (at == std::string_view::npos) break;
    const size_t end = tpl.find('@', at + 1);
    if (end == std::string_view::npos) break;
    const std::string_view key = tpl.substr(at, end + 1 - at);
    size_t k = 0;
    while (k < values.size() && values[k].first != key) ++k;
    if (k == values.size()) throw std::runtime_error("viewer template: unknown placeholder " + std::string(key));
    out.append(tpl.substr(pos, at - pos));
    out += values[k].second;
    used[k] = true;
    pos = end + 1;
  }
  out.append(tpl.substr(pos));
  for (size_t k = 0; k < values.size(); ++k)
    if (!used[k]) throw std::runtime_error("viewer template: placeholder " + values[k].first + " missing");
  return out;
}

}  // namespace

std::string renderViewerHtml(const PathDocument& doc) {
  const std::string title = "gapf viewer: " + (doc.name.empty() ? std::string("path") : doc.name);
  return fillTemplate(viewer::templateHtml(),
                      {{"@GAPF_TITLE@", htmlEscape(title)},
                       {"@GAPF_THREE_LICENSE@", htmlEscape(viewer::threeLicense())},
                       {"@GAPF_PATH_JSON@", scriptSafeJson(doc.json)},
                       {"@GAPF_ORBIT_URL@", "data:text/javascript;base64," + base64(viewer::orbitControls())},
                       {"@GAPF_THREE_URL@", "data:text/javascript;base64," + base64(viewer::threeModule())}});
}

}  // namespace gapf::pipeline
