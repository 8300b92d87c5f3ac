#include "gapf/common/atomic_file.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/batch_safety.hpp"
#include "gapf/pipeline/commands.hpp"

#include <algorithm>
#include <exception>
#include <string>
#include <string_view>
#include <ostream>

namespace gapf::pipeline {

std::string terminalSafe(std::string_view m, std::size_t max_bytes) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  out.reserve(std::min(m.size(), max_bytes) + 16);
  auto escape = [&](unsigned char c) {
    out += "\\x";
    out += kHex[c >> 4];
    out += kHex[c & 15];
  };
  std::size_t i = 0;
  for (; i < m.size() && i < max_bytes;) {
    const auto c = static_cast<unsigned char>(m[i]);
    if (c < 0x80) {
      if (c < 0x20 && c != '\n' && c != '\t') escape(c);
      else if (c == 0x7f) escape(c);
      else out += static_cast<char>(c);
      ++i;
      continue;
    }
    // A UTF-8 sequence: its length from the lead byte, every continuation byte 10xxxxxx.
    const std::size_t len = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 && c <= 0xdf ? 2 : 0;
    bool valid = len > 0 && i + len <= m.size();
    for (std::size_t k = 1; valid && k < len; ++k) valid = (static_cast<unsigned char>(m[i + k]) & 0xc0) == 0x80;
    if (valid) {
      out.append(m.substr(i, len));
      i += len;
    } else {
      escape(c);
      ++i;
    }
  }
  if (i < m.size()) out += "...";
  return out;
}

int exitCodeOfCurrentException(std::ostream& err) {
  try {
    throw;
  } catch (const Interrupted& e) {
    return 128 + e.signal();  // gapf run logged where it stopped: 130 (SIGINT) / 143 (SIGTERM)
  } catch (const gapf::InputError& e) {
    err << "gapf: error: " << terminalSafe(e.what()) << "\n";
    return 2;
  } catch (const gapf::OutputError& e) {
    err << "gapf: error: " << terminalSafe(e.what()) << "\n";
    return e.usage() ? 2 : 4;  // 4 = an output could not be written (disk full, I/O)
  } catch (const std::exception& e) {
    err << "gapf: internal error: " << terminalSafe(e.what()) << "\n";
    return 3;
  } catch (...) {
    err << "gapf: internal error: an exception that is not a std::exception\n";
    return 3;
  }
}

}  // namespace gapf::pipeline
