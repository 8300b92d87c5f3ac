#pragma once
// Greedy non-maximum suppression written plainly, as the tests' reference for the detector's: over
// candidates sorted best first, each one not suppressed by a kept one is kept.
#include <cstddef>
#include <vector>

namespace gapf::testing {

// suppresses(kept, later): whether the kept candidate removes the later one (same class, overlap
// above the threshold).
template <class T, class Suppresses>
std::vector<T> greedyNms(const std::vector<T>& sorted, Suppresses suppresses) {
  std::vector<T> keep;
  std::vector<char> dead(sorted.size(), 0);
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (dead[i]) continue;
    keep.push_back(sorted[i]);
    for (std::size_t j = i + 1; j < sorted.size(); ++j) {
      if (suppresses(sorted[i], sorted[j])) dead[j] = 1;
    }
  }
  return keep;
}

}  // namespace gapf::testing
