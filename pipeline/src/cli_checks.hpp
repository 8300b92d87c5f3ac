#pragma once
// Number checks for the CLI's options. CLI11's Range lets NaN through (every comparison with NaN
// is false) and accepts inf: these do not. A failing check is a CLI11 ValidationError, which
// names the option; main() exits 2.
#include <CLI/CLI.hpp>

#include <cmath>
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

// Largest metre value an option takes: distances beyond 1000 km are typing errors, and far below
// where double arithmetic on them loses the centimetres.
constexpr double kMaxMetres = 1e6;

}  // namespace gapf::pipeline
