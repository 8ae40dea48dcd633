// SPDX-License-Identifier: GPL-3.0-or-later
// The root of a noisy monotone response and its confidence interval by inverse prediction: the
// answer of a one-parameter calibration to one measured value (e.g. the rolling friction that gives
// the lab's angle of repose), from every seed of every evaluation near the root.
//
// Method. The seed-level points (x_i, y_i) (each seed of each evaluated parameter value is one
// point, so that evaluations with more seeds weigh more) are fitted by ordinary least squares with
// a straight line y = a + b x over the m distinct parameter values nearest the root (m = 3 to 5,
// re-centred once on the fitted root; widened one value at a time while the slope is not
// significant, as when the final evaluations cluster at the root and pin only the line's level). The residual variance
// s^2 (n - 2 degrees of freedom) holds the seed-to-seed noise and any lack of fit. The root is x0 = (T - a) / b, T the
// target. Its confidence interval (level c) is Fieller's: the x with
//     (a + b x - T)^2 <= t^2 [ var(a) + 2 x cov(a, b) + x^2 var(b) + s_T^2 ],
// t the Student quantile (1 + c) / 2 with n - 2 degrees of freedom, s_T the target's standard error.
// The set is a bounded interval only when the slope is significant (b^2 > t^2 var(b)); otherwise the
// data do not identify the root (bounded = false, lo / hi are the search range).
//
// The target is itself a realisation (issue 26). A lab angle is one pile of a random packing: it
// scatters about the ensemble mean like one simulated seed does. With lab_realisations = N > 0 the
// target is the mean of N such realisations, and its variance is
//     s_T^2 = s_m^2 + s^2 / N,
// s_m the measurement's own standard error (given, e.g. a photograph's left / right spread) and s^2
// the seed-level residual variance of the line near the root, the realisations' own spread at the
// answer. This is the classical calibration (inverse prediction) interval of a new observation
// (Draper & Smith, Applied Regression Analysis, 3.2), with the same t (s^2 is the same estimate).
// N = 0 treats the target as exact but for s_m (a lab that repeated its test and gives the mean's
// standard error as s_m). The interval that counts the simulations alone (s_T = s_m) is kept beside
// it: more seeds shrink that part only, and the search's stop rule reads it.
#pragma once
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace demcal::calib {

struct SeedPoints {  // one evaluation: its parameter value and the response per seed
  double x = 0.0;
  std::vector<double> y;
};

struct RootFit {
  bool ok = false;       // a line could be fitted (at least 2 distinct x and 3 seed points)
  bool bounded = false;  // the interval is finite (the slope is significant)
  double root = 0.0, lo = 0.0, hi = 0.0;
  double intercept = 0.0, slope = 0.0, residual_sd = 0.0;
  int points = 0, values = 0;     // seed points and distinct parameter values used
  double x_lo = 0.0, x_hi = 0.0;  // the range of the parameter values used
  std::string note;               // why not ok / not bounded, or that the root is extrapolated
  // the line's covariance and the Student quantile of the interval: its confidence band is
  // a + b x +- band(x) (the pictures draw it)
  double var_intercept = 0.0, var_slope = 0.0, cov_intercept_slope = 0.0, t_quantile = 0.0;
  // The parts of the interval (issue 26): the one with the simulations' noise and the measurement's
  // own alone (s_T = s_m), the lab realisations' standard deviation s / sqrt(N) (0 for N = 0), and
  // the target's standard error used for lo / hi.
  bool sim_bounded = false;
  double sim_lo = 0.0, sim_hi = 0.0, lab_sd = 0.0, target_sd = 0.0;
  int lab_realisations = 0;
  // The 95 % half-width to first order, (t / |b|) sqrt(var_line(x0) / m + s_m^2 + s^2 / N), for a
  // study with m times the seeds and N lab realisations: how the interval shrinks with either.
  double planned_half_width(double seed_factor, int lab_n) const;
  // The root is identified by the data within the search range: a bounded interval, the root inside
  // the range, and the interval at most half the range wide (issue 30 item 20: a target of 89 deg
  // gave a root clamped to the range with an interval [2.70, 4.17] beyond it, "identified").
  bool identified_in(double range_lo, double range_hi) const {
    return bounded && root >= range_lo && root <= range_hi && hi - lo <= 0.5 * (range_hi - range_lo);
  }
  double band(double x) const {
    return t_quantile * std::sqrt(std::max(0.0, var_intercept + 2 * x * cov_intercept_slope + x * x * var_slope));
  }
};

// The straight line y = a + b x by ordinary least squares through every finite seed value of every
// point (n of them), with the residual variance s2 (n - 2 degrees of freedom) and the covariance of
// (a, b); n < 3 or a single x gives b = 0 and zero variances.
struct SeedLine {
  double a = 0, b = 0, s2 = 0, var_a = 0, var_b = 0, cov = 0;
  int n = 0;
  double at(double x) const { return a + b * x; }
  double sd_at(double x) const { return std::sqrt(std::max(0.0, var_a + 2 * x * cov + x * x * var_b)); }
  double t(double confidence) const;  // Student quantile (1 + c) / 2 with n - 2 degrees of freedom
};
SeedLine fit_seed_line(const std::vector<SeedPoints>& points);

// range_lo / range_hi: the search range (the interval is clipped to it, and an unbounded one is it).
// target_standard_error: s_m above; lab_realisations: N above (0: the target exact but for s_m).
// target_dof: s_m's degrees of freedom where it is itself estimated (e.g. photo_view_error's,
// pooled over many piles): the quantile is then Student's with the Welch-Satterthwaite degrees of
// freedom of the whole variance at the root; 0 (the default): the line's n - 2 for all of it.
RootFit fit_root(const std::vector<SeedPoints>& evaluations, double target, double target_standard_error,
                 double confidence, double range_lo, double range_hi, int lab_realisations = 0,
                 double target_dof = 0.0);

// s_m of an angle measured on one photograph of a pile (issue 26). A photograph shows 2 flanks;
// the candidates' silhouette angle is the mean of a pile's 2 v flanks (v views), and the line's
// seed-level residuals already count how that mean scatters from pile to pile. What they do not
// count: how the mean of 2 flanks scatters about the mean of 2 v flanks of the same pile, for
// flanks that scatter by sigma_f about their pile's mean:
//   s_m = sigma_f sqrt(1/2 - 1/(2 v)),   sigma_f^2 = the mean of the piles' flank variances,
// pooled over every simulated pile (flank_sds: each pile's standard deviation over its 2 v flanks,
// 2 v - 1 degrees of freedom each), instead of the photograph's own |left - right| / 2, a
// one-degree-of-freedom estimate that made intervals too narrow one time in three or more
// (results/coverage/photo.md). NaN where no pile gives a finite flank spread.
double photo_view_error(const std::vector<double>& flank_sds, int views);

// The s_m a photograph's angle gets: photo_view_error, with its degrees of freedom (the piles'
// 2 v - 1 each), unless the photograph's own two flanks differ by more than the simulated piles'
// flanks do: own_sd = |left - right| / 2 estimates sigma_f^2 / 2 with one degree of freedom, and
// where F = 2 own_sd^2 / sigma_f^2 lies above the 99 % point of F(1, dof) the photographed pile is
// not like the simulated ones, and its own spread is used, with its one degree of freedom. Also
// the photograph's own where no pile gives a flank spread (dof 0: taken as known, as before).
struct PhotoError {
  double sd = 0.0, dof = 0.0;  // s_m and its degrees of freedom (fit_root's target_dof)
  bool pooled = false;         // the piles' pooled flank spread (else the photograph's own)
  int piles = 0;
  double flank_sd = 0.0, F = 0.0, F99 = 0.0;
};
PhotoError photo_error(const std::vector<double>& flank_sds, int views, double own_sd);

}  // namespace demcal::calib
