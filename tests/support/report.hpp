// SPDX-License-Identifier: GPL-3.0-or-later
// Verification tests print each measured value next to its reference in one greppable line, so
// that `scripts/verification_report` can collect them into results/verification.md:
//   VERIFY | what | measured | reference | relative error | tolerance
#pragma once
#include <cmath>
#include <cstdio>
#include <string>

namespace demcal::testing {

inline void report(const std::string& what, double measured, double reference, double tolerance) {
  const double rel = reference != 0.0 ? std::fabs(measured - reference) / std::fabs(reference) : std::fabs(measured);
  std::printf("VERIFY | %s | %.10g | %.10g | %.3g | %.3g\n", what.c_str(), measured, reference, rel, tolerance);
}

}  // namespace demcal::testing
