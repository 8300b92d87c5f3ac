#pragma once
// A number for a message: printf's %.<digits>g (fixed or exponent notation, whichever is shorter,
// `digits` significant digits, no trailing zeros).
#include <cstdio>
#include <string>

namespace gapf {

inline std::string significantDigits(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace gapf
