// SPDX-License-Identifier: GPL-3.0-or-later
// Mean, sample standard deviation and standard error of the mean, s / sqrt(K) (0 for one value),
// of K measured values (e.g. one angle of repose per seed). NaN mean for no values.
#pragma once
#include <cmath>
#include <vector>

namespace demcal {

struct SampleStats {
  double mean = NAN, sd = 0.0, standard_error = 0.0;
};

inline SampleStats sample_stats(const std::vector<double>& v) {
  SampleStats s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  if (v.size() > 1) {
    double q = 0;
    for (double x : v) q += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(q / (v.size() - 1));
    s.standard_error = s.sd / std::sqrt(static_cast<double>(v.size()));
  }
  return s;
}

}  // namespace demcal
