#pragma once
// Internal: golden-section search for the minimum of a convex function on [lo, hi], shared by the
// segment collision decision (primitive_world.cpp) and the segment distance (segment_distance.cpp).
// The distance to a convex solid is convex along a line, and `lipschitz`-Lipschitz in the line's
// parameter, so the best value m seen with the bracket [lo, hi] bounds the minimum:
// m - lipschitz (hi - lo) <= min <= m.
#include <algorithm>

namespace gapf::world::detail {

struct GoldenSearch {
  // +1: min <= decide (value: a value at or below it); 0: min > decide (value: a certified lower
  // bound above it); -1: undecided when the search stopped (value: the best value seen).
  int decision = -1;
  double value = 0.0;
  double lo = 0.0, hi = 0.0;  // the final bracket
};

// Stops when the answer to "min <= decide?" is known (a NaN decide never is), after
// max_iterations, or once lipschitz (hi - lo) is no longer above `tolerance`.
template <class F>
GoldenSearch goldenSection(const F& f, double lo, double hi, double lipschitz, double decide, double tolerance,
                           int max_iterations) {
  constexpr double kInvPhi = 0.6180339887498949;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < max_iterations && (hi - lo) * lipschitz > tolerance; ++it) {
    const double m = std::min(f1, f2);
    if (m <= decide) return {1, m, lo, hi};
    if (m - (hi - lo) * lipschitz > decide) return {0, m - (hi - lo) * lipschitz, lo, hi};
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = f(x2);
    }
  }
  return {-1, std::min(f1, f2), lo, hi};
}

}  // namespace gapf::world::detail
