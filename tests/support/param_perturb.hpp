#pragma once
// A visitor that moves every declared setting (gapf/common/param_visitor.hpp) off its value and
// stays inside the declared range: a round trip through the JSON writer and reader of such a
// configuration fails for a reader that ignores a key or a writer that drops one, which a round
// trip of the defaults cannot show.
#include "gapf/common/param_visitor.hpp"

#include <cmath>
#include <string>

namespace gapf::testing {

class Perturb final : public ParamVisitor {
 public:
  void number(const char*, double& v, const Range& r, const char*) override { v = moved(v, r); }
  void integer(const char*, int& v, const Range& r, const char*) override {
    v = r.contains(v + 1) ? v + 1 : v - 1;
  }
  void count(const char*, std::uint64_t& v, const Range& r, const char*) override {
    v = r.contains(static_cast<double>(v + 1)) ? v + 1 : v - 1;
  }
  void flag(const char*, bool& v, const char*) override { v = !v; }
  void choice(const char*, std::string& v, const std::vector<std::string>& options, const char*) override {
    for (std::size_t i = 0; i < options.size(); ++i)
      if (options[i] == v) {
        v = options[(i + 1) % options.size()];
        return;
      }
  }
  void text(const char*, std::string& v, const char*) override { v += "x"; }
  void optionalNumber(const char*, std::optional<double>& v, const Range& r, const char*) override {
    v = v ? moved(*v, r) : moved(r.contains(1.0) ? 1.0 : r.min, r);
  }
  void interval(const char*, double& lo, double& hi, const Range& r, const char*) override {
    const double a = moved(lo, r), b = moved(hi, r);
    lo = std::min(a, b);
    hi = std::max(a, b) + (a == b ? 0.5 : 0.0);
  }
  void perClass(const char*, std::array<double, 4>& v, const Range& r, const char*) override {
    for (double& x : v) x = moved(x, r);
  }
  void object(const char*, const char*, const std::function<void(ParamVisitor&)>& body) override { body(*this); }

  // A different value in `r`: up by an eighth, else down, else halfway to the lower end.
  static double moved(double v, const Range& r) {
    const double step = 0.125 * (std::abs(v) + 1.0);
    if (r.contains(v + step)) return v + step;
    if (r.contains(v - step)) return v - step;
    return 0.5 * (v + r.min);
  }
};

// `c` with every declared field moved (visitParams found by ADL).
template <class C>
C perturbed(C c) {
  Perturb p;
  visitParams(p, c);
  return c;
}

}  // namespace gapf::testing
