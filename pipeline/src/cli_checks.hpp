#pragma once
// Number checks for the CLI's options. CLI11's Range lets NaN through (every comparison with NaN
// is false) and accepts inf: these do not. A failing check is a CLI11 ValidationError, which
// names the option; main() exits 2.
#include <CLI/CLI.hpp>

#include "gapf/common/atomic_file.hpp"

#include <cstdio>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

namespace gapf::pipeline {

// A finite number in [lo, hi] (or (lo, hi] with lo_open).
inline CLI::Validator finiteIn(double lo, double hi, bool lo_open = false) {
  std::ostringstream desc;
  desc << "finite number in " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
  const std::string d = desc.str();
  return CLI::Validator(
      [lo, hi, lo_open, d](std::string& text) -> std::string {
        double v = 0.0;
        try {
          size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) return "'" + text + "' is not a number (expected a " + d + ")";
        } catch (const std::exception&) {
          return "'" + text + "' is not a number (expected a " + d + ")";
        }
        if (!std::isfinite(v) || v > hi || (lo_open ? !(v > lo) : !(v >= lo)))
          return "must be a " + d + ", got '" + text + "'";
        return {};
      },
      d);
}

// --seed: decimal digits only, at most 2^64 - 1 (CLI11 alone turns "-1" and 20-digit overflows
// into 2^64 - 1 silently).
inline CLI::Validator seedValidator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const char* end = text.data() + text.size();
        const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (!digits || ec != std::errc() || ptr != end)
          return "'" + text + "' is not an integer in [0, 18446744073709551615]";
        return "";
      },
      "UINT64");
}

// Where a command prints its summary: stderr when its output goes to stdout (`--out -`,
// /dev/stdout), so that the output stays the file it names.
inline std::FILE* summaryStream(const std::string& out) {
  try {
    return gapf::resolveOutput(out).fd == 1 ? stderr : stdout;
  } catch (const std::exception&) {
    return stdout;  // the writer reports the path
  }
}

// Largest metre value an option takes: distances beyond 1000 km are typing errors, and far below
// where double arithmetic on them loses the centimetres.
constexpr double kMaxMetres = 1e6;

}  // namespace gapf::pipeline
