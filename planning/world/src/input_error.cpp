#include "gapf/common/input_error.hpp"
#include "gapf/common/quote.hpp"

#include <utility>

namespace gapf {

InputError::InputError(const std::string& problem) : std::runtime_error(problem), problem_(problem) {}

InputError::InputError(const std::string& problem, Where where)
    : std::runtime_error(compose(problem, where)), problem_(problem), where_(std::move(where)) {}

std::string InputError::compose(const std::string& problem, const Where& where) {
  std::string out;
  if (!where.file.empty()) {
    out += where.file;
    if (where.line > 0) out += ":" + std::to_string(where.line);
    out += ": ";
  }
  if (!where.field.empty()) out += where.field + ": ";
  return out + problem;
}

std::string quoteUserBytes(std::string_view bytes, std::size_t max_bytes) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  const std::size_t n = bytes.size() < max_bytes ? bytes.size() : max_bytes;
  out.reserve(n + 8);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (bytes.size() > n) out += "...";
  return out;
}

}  // namespace gapf
