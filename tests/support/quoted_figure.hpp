#pragma once
// A figure that a README quotes as measured by this test, asserted with the tolerance stated here:
// when the code changes the figure, the test fails and names the document to update with it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace gapf::testing {

inline ::testing::AssertionResult quotedFigure(double measured, double quoted, double tolerance, const std::string& where) {
  if (std::abs(measured - quoted) <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "measured " << measured << ", but " << where << " quotes " << quoted << " (+-"
                                       << tolerance << "): update the figure there with the change";
}

}  // namespace gapf::testing
