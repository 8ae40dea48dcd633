// SPDX-License-Identifier: GPL-3.0-or-later
// Every study point is an ensemble of realisations: independent random packings of the same inputs
// (one seed each). This is what a point reports and how many realisations it runs.
//
//   estimate(values)    n, mean, sample sd, standard error s / sqrt(n) and the 95 % interval of the
//                       mean, mean +- t_{0.975, n-1} s / sqrt(n) (Student; NaN bounds for n < 2).
//                       NaN values (a realisation that did not measure it, e.g. no T_c within the
//                       drainage) are left out and counted as missing.
//   PrecisionRule       run realisations until the 95 % interval of one measurement is within
//                       +- relative_ci95 of its mean, at least min_realisations and at most
//                       max_realisations of them (precision_state says which: more, reached,
//                       capped). A realisation that did not measure it counts toward the cap, not
//                       toward the interval.
//   band_on_grid(...)   time series (e.g. z / D_t against T = t / T_c) averaged on a common grid:
//                       each realisation linearly interpolated at every grid point it spans (never
//                       extrapolated), then the estimate across them per point (mean and 95 % band
//                       of the mean; n says how many realisations a point holds).
#pragma once
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace demcal::calib {

struct Estimate {
  int n = 0, missing = 0;
  double mean = NAN, sd = NAN, standard_error = NAN, lo = NAN, hi = NAN;
  double half_width() const { return 0.5 * (hi - lo); }
  double relative_half_width() const { return half_width() / std::fabs(mean); }
};
Estimate estimate(const std::vector<double>& values, double confidence = 0.95);

// The ratio a / b of two independent means (e.g. T_c at one particle scale over T_c at the
// reference), by the delta method: se_r = |r| sqrt((se_a / a)^2 + (se_b / b)^2), and its 95 %
// interval with t on min(n_a, n_b) - 1 degrees of freedom (conservative beside Welch's). n is that
// smaller count; NaN bounds where either has fewer than 2 values.
Estimate ratio(const Estimate& a, const Estimate& b, double confidence = 0.95);

struct PrecisionRule {
  std::string measurement;
  double relative_ci95 = 0.10;
  int min_realisations = 3, max_realisations = 12;
};
enum class PrecisionState { More, Reached, Capped };
PrecisionState precision_state(const std::vector<double>& values, const PrecisionRule& rule);
// How many realisations the rule will probably need, from the values so far: the smallest n above
// values.size() (at most max_realisations) whose interval t_{0.975, n-1} sd / sqrt(n) would be within
// the rule at the present mean and sd; max_realisations where none is; values.size() where the
// rule says reached or capped already. A scheduler starts that many at once, not one at a time.
std::size_t predicted_realisations(const std::vector<double>& values, const PrecisionRule& rule);
const char* precision_state_name(PrecisionState s);  // "more", "reached", "capped"

// The realisations of a study point: a fixed list of seeds, or (with a precision rule) the seeds
// first, first + 1, ... up to max_realisations, run until the rule is met.
struct Realisations {
  std::vector<std::uint64_t> seeds;
  std::optional<PrecisionRule> precision;
  // How many to run before the rule is first tested (all of a fixed list).
  std::size_t first_batch() const {
    return precision ? std::min<std::size_t>(seeds.size(), precision->min_realisations) : seeds.size();
  }
};
std::vector<std::uint64_t> consecutive_seeds(std::uint64_t first, int count);

struct Band {
  std::vector<double> x, mean, lo, hi;
  std::vector<int> n;
};
// xs[k], ys[k]: realisation k's series, x ascending. Grid points no realisation spans have n = 0.
Band band_on_grid(const std::vector<std::vector<double>>& xs, const std::vector<std::vector<double>>& ys,
                  const std::vector<double>& grid, double confidence = 0.95);
std::vector<double> uniform_grid(double lo, double hi, int points);

}  // namespace demcal::calib
