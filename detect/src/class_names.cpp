#include "gapf/common/input_error.hpp"
#include "gapf/detect/class_names.hpp"


#include <cctype>
#include <fstream>
#include <map>
#include <string>

namespace gapf::detect {

namespace {

// A small recursive-descent reader for the literal ultralytics writes with str(dict): Python's repr
// of {int: str}. Python picks the quote character per string and escapes with backslashes.
class LiteralReader {
 public:
  LiteralReader(std::string_view text, std::string_view source) : t_(text), src_(source) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(std::string(src_) + ": cannot parse class names: " + what + " at character " +
                      std::to_string(p_) + " of \"" + std::string(t_.substr(0, 120)) +
                      (t_.size() > 120 ? "..." : "") + "\"");
  }
  void ws() {
    while (p_ < t_.size() && std::isspace(static_cast<unsigned char>(t_[p_]))) ++p_;
  }
  bool peek(char c) {
    ws();
    return p_ < t_.size() && t_[p_] == c;
  }
  void expect(char c) {
    if (!peek(c)) fail(std::string("expected '") + c + "'");
    ++p_;
  }
  bool atEnd() {
    ws();
    return p_ >= t_.size();
  }

  std::string str() {
    ws();
    if (p_ >= t_.size() || (t_[p_] != '\'' && t_[p_] != '"')) fail("expected a quoted string");
    const char q = t_[p_++];
    std::string out;
    while (true) {
      if (p_ >= t_.size()) fail("unterminated string");
      char c = t_[p_++];
      if (c == q) break;
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (p_ >= t_.size()) fail("unterminated escape");
      c = t_[p_++];
      switch (c) {
        case 'n': out.push_back('\n'); break;
        case 't': out.push_back('\t'); break;
        case 'r': out.push_back('\r'); break;
        case '\\': case '\'': case '"': out.push_back(c); break;
        case 'x': case 'u': case 'U': {
          const int digits = c == 'x' ? 2 : c == 'u' ? 4 : 8;
          if (p_ + digits > t_.size()) fail("short \\" + std::string(1, c) + " escape");
          unsigned long cp = 0;
          for (int k = 0; k < digits; ++k) {
            const char h = t_[p_++];
            if (!std::isxdigit(static_cast<unsigned char>(h))) fail("bad hex digit in escape");
            cp = cp * 16 + static_cast<unsigned long>(std::isdigit(static_cast<unsigned char>(h))
                                                          ? h - '0'
                                                          : std::tolower(h) - 'a' + 10);
          }
          appendUtf8(out, cp);
          break;
        }
        default: fail(std::string("unknown escape \\") + c);
      }
    }
    return out;
  }

  long key() {
    ws();
    const bool quoted = p_ < t_.size() && (t_[p_] == '\'' || t_[p_] == '"');
    std::string digits = quoted ? str() : std::string();
    if (!quoted) {
      while (p_ < t_.size() && std::isdigit(static_cast<unsigned char>(t_[p_]))) digits.push_back(t_[p_++]);
    }
    if (digits.empty() || digits.size() > 6) fail("expected a class id (non-negative integer)");
    for (char d : digits) {
      if (!std::isdigit(static_cast<unsigned char>(d))) fail("class id \"" + digits + "\" is not an integer");
    }
    return std::stol(digits);
  }

  std::size_t pos() const { return p_; }

 private:
  static void appendUtf8(std::string& out, unsigned long cp) {
    if (cp < 0x80) {
      out.push_back(static_cast<char>(cp));
    } else if (cp < 0x800) {
      out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
      out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else if (cp < 0x10000) {
      out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
      out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else {
      out.push_back(static_cast<char>(0xF0 | (cp >> 18)));
      out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    }
  }

  std::string_view t_;
  std::string_view src_;
  std::size_t p_ = 0;
};

}  // namespace

std::vector<std::string> parseNamesLiteral(std::string_view text, std::string_view source) {
  LiteralReader r(text, source);
  std::vector<std::string> names;
  if (r.peek('[')) {
    r.expect('[');
    if (!r.peek(']')) {
      do {
        names.push_back(r.str());
      } while (r.peek(',') && (r.expect(','), !r.peek(']')));  // trailing comma allowed
    }
    r.expect(']');
  } else {
    r.expect('{');
    std::map<long, std::string> by_id;
    if (!r.peek('}')) {
      do {
        const long id = r.key();
        r.expect(':');
        std::string name = r.str();
        if (!by_id.emplace(id, std::move(name)).second) r.fail("duplicate class id " + std::to_string(id));
      } while (r.peek(',') && (r.expect(','), !r.peek('}')));
    }
    r.expect('}');
    if (!by_id.empty()) {
      const long n = by_id.rbegin()->first + 1;
      if (n > 100000) r.fail("class id too large");
      names.resize(static_cast<std::size_t>(n));
      for (long i = 0; i < n; ++i) {
        auto it = by_id.find(i);
        names[i] = it != by_id.end() ? it->second : "class" + std::to_string(i);
      }
    }
  }
  if (!r.atEnd()) r.fail("unexpected text after the literal");
  if (names.empty()) r.fail("no class names");
  return names;
}

std::vector<std::string> readNamesFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read names file " + path.string());
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t\r");
    const auto e = line.find_last_not_of(" \t\r");
    lines.push_back(b == std::string::npos ? std::string() : line.substr(b, e - b + 1));
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  if (lines.empty()) throw InputError("names file " + path.string() + " has no class names");
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].empty()) {
      throw InputError("names file " + path.string() + ": line " + std::to_string(i + 1) +
                        " is blank (one class name per line, line i = class i - 1)");
    }
  }
  return lines;
}

}  // namespace gapf::detect
