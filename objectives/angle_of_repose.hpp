// SPDX-License-Identifier: GPL-3.0-or-later
// Objective: misfit between a measured angle of repose (the lab's, in degrees) and the simulated
// one, averaged over K random packings (seeds):
//   misfit = (mean_k AoR_k - AoR_target)^2            [deg^2]
// The standard error of the mean, s / sqrt(K), is reported with it so that the calibration does
// not chase noise (its stopping tolerance must not be set below it).
#pragma once
#include <string>
#include <vector>

namespace demcal::objectives {

struct AngleOfReposeMisfit {
  double misfit = 0.0;  // deg^2
  double mean_deg = 0.0;
  double standard_error = 0.0;  // deg; 0 for a single seed
};

class AngleOfReposeObjective {
 public:
  explicit AngleOfReposeObjective(double target_deg);
  // Throws InputError for no values or a non-finite one.
  AngleOfReposeMisfit operator()(const std::vector<double>& aor_deg_per_seed) const;
  double target() const { return target_; }

 private:
  double target_;
};

}  // namespace demcal::objectives
