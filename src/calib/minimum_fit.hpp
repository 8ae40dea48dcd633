// SPDX-License-Identifier: GPL-3.0-or-later
// The minimiser of a noisy misfit of one parameter and the range the data cannot tell from it: the
// answer of a one-parameter fit to fields (e.g. the rolling friction from a PIV misfit), where the
// misfit has a floor (another grain arrangement than the lab's never matches it exactly) and is
// flat where the fields stop responding to the parameter.
//
// Method. A parabola m(x) = c0 + c1 x + c2 x^2 is fitted by least squares, weighted by 1 / s_i^2
// (s_i the noise of evaluation i's misfit, see below), to the evaluations at the q distinct
// parameter values nearest the best one (q = 5 where there are, at least 3; while c2 is not more
// than 2 standard errors above 0, the next nearest value joins, up to all of them). Where c2 > 0 the
// minimiser is x* = -c1 / (2 c2), clipped to the range; otherwise the best evaluation is the answer.
// The interval is the set of x whose fitted misfit lies within z s* of the minimum,
//     m(x) - m(x*) <= z s*,   z = 1.96 (95 %),
// s* the noise of the minimum, pooled over the evaluations the parabola uses (the root mean square
// of their noises; one evaluation's few-seed standard error is too uncertain to set it alone).
// Where the parabola is flat or opens downwards, or the set reaches a bound of the range, or spans more than half of
// it, or is not closed by the data (no evaluation beyond it on one side whose misfit exceeds the minimum + z s*), the
// parameter is not identified. Where the points scatter about the parabola by more than their noise (chi^2 / dof > 1
// over the values used), s* is scaled by sqrt(chi^2 / dof) and the note says so. Where no evaluation has a noise (one
// seed per candidate), it is unknown, never 0: with more than 3 evaluations it is the scatter about the parabola
// (sqrt(chi^2 / dof) at unit weights), with 3 the parameter is not identified. The noise of an evaluation's misfit is
// the standard error of the per-seed misfits, sd / sqrt(K) (an ensemble misfit is lower than the mean of the per-seed
// ones, but its scatter across candidates is of that size).
#pragma once
#include <cmath>
#include <string>
#include <vector>

namespace demcal::calib {

struct MisfitPoint {
  double x = 0.0;
  double misfit = 0.0;
  double noise = 0.0;  // standard error of the misfit (> 0; 0: unknown, the smallest one given is used)
};

struct MinimumFit {
  bool ok = false;          // a parabola could be fitted (3 distinct values)
  bool identified = false;  // bounded interval inside the range, narrower than half of it
  double x = 0.0, lo = 0.0, hi = 0.0;
  double c0 = 0, c1 = 0, c2 = 0;
  double floor = 0.0, noise = 0.0;  // fitted minimum misfit and the noise used
  int values = 0;
  double x_lo = 0.0, x_hi = 0.0;  // the range of the parameter values the parabola used
  std::string note;
};

MinimumFit fit_minimum(const std::vector<MisfitPoint>& points, double range_lo, double range_hi, double z = 1.96);

// The lab's field is one realisation too (issue 26). The interval above counts how noisy the
// simulated ensemble's misfit is; it does not count that the lab's field is itself one random
// packing, which can look like the ensemble mean of another parameter value. The spread that the
// lab's realisation gives the answer is measured from the simulations, by exchangeability: the lab
// realisation and each simulated one are draws of the same random packing, so the K simulated
// realisations, each fitted alone to the lab (the minimiser x_k of seed k's own misfit curve over
// the candidates; common random numbers make each curve smooth), scatter about the ensemble's
// answer as a lab realisation would. To first order, with fields f_k = mu(x) + e_k and the lab
// L = mu(x_true) + e_L, x_k - x_true ~ g (e_L - e_k) and the ensemble's x* - x_true ~ g (e_L - mean e_k),
// so s_x^2 = var_k(x_k) estimates g^2 var(e) and
//     var(x* - x_true) = s_x^2 (1 / N + 1 / K),
// N the lab realisations the measured field averages (1: one test). The interval is
//     [x* - h, x* + h] joined with the simulations' own interval,  h = t_{K-1} s_x sqrt(1 / N + 1 / K),
// t the Student quantile (1 + c) / 2 with K - 1 degrees of freedom (s_x is estimated from K
// answers). Leave-one-out or a parametric bootstrap of pseudo-labs would need every seed's fields
// at every candidate kept beside the log; this needs only each seed's own misfit, which the log
// holds, so a resumed fit gives the same interval. With one seed there is no spread to measure: the
// interval counts the simulations only and says so.
struct RealisationSpread {
  std::vector<double> answers;  // x_k, one per seed
  double sd = NAN;              // s_x
  double t = NAN;               // Student quantile, K - 1 degrees of freedom
  int seeds = 0, lab_realisations = 1;
  double half = NAN;  // h
  // h for a study with m times the seeds and N lab realisations (the same s_x and t).
  double planned_half_width(double seed_factor, int lab_n) const;
};

// per_seed[k]: seed k's own misfit at each evaluated value (noise 0).
RealisationSpread realisation_spread(const std::vector<std::vector<MisfitPoint>>& per_seed, double range_lo,
                                     double range_hi, int lab_realisations, double confidence = 0.95);

// The fit whose interval counts the lab's realisation: [x* - h, x* + h] joined with the simulations'
// interval, clipped to the range; identified where the simulations' fit is and the interval spans at
// most half the range ("not identified by this measurement" otherwise, in the note).
MinimumFit with_lab_realisation(const MinimumFit& simulations, const RealisationSpread& s, double range_lo,
                                double range_hi);

}  // namespace demcal::calib
