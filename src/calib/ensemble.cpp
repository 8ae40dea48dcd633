// SPDX-License-Identifier: GPL-3.0-or-later
#include "calib/ensemble.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>

namespace demcal::calib {

Estimate estimate(const std::vector<double>& values, double confidence) {
  Estimate e;
  double sum = 0;
  for (double v : values)
    if (std::isfinite(v)) sum += v, ++e.n;
  e.missing = static_cast<int>(values.size()) - e.n;
  if (e.n == 0) return e;
  e.mean = sum / e.n;
  if (e.n < 2) return e;
  double q = 0;
  for (double v : values)
    if (std::isfinite(v)) q += (v - e.mean) * (v - e.mean);
  e.sd = std::sqrt(q / (e.n - 1));
  e.standard_error = e.sd / std::sqrt(static_cast<double>(e.n));
  const double t = gsl_cdf_tdist_Pinv(0.5 * (1 + confidence), e.n - 1);
  e.lo = e.mean - t * e.standard_error, e.hi = e.mean + t * e.standard_error;
  return e;
}

Estimate ratio(const Estimate& a, const Estimate& b, double confidence) {
  Estimate r;
  r.n = std::min(a.n, b.n);
  r.mean = a.mean / b.mean;
  if (r.n < 2) return r;
  r.standard_error = std::fabs(r.mean) * std::hypot(a.standard_error / a.mean, b.standard_error / b.mean);
  const double t = gsl_cdf_tdist_Pinv(0.5 * (1 + confidence), r.n - 1);
  r.lo = r.mean - t * r.standard_error, r.hi = r.mean + t * r.standard_error;
  return r;
}

PrecisionState precision_state(const std::vector<double>& values, const PrecisionRule& rule) {
  const int run = static_cast<int>(values.size());
  if (run >= rule.min_realisations) {
    const Estimate e = estimate(values);
    if (e.n >= 2 && e.relative_half_width() <= rule.relative_ci95) return PrecisionState::Reached;
  }
  return run >= rule.max_realisations ? PrecisionState::Capped : PrecisionState::More;
}

std::size_t predicted_realisations(const std::vector<double>& values, const PrecisionRule& rule) {
  const std::size_t run = values.size(), cap = static_cast<std::size_t>(std::max(rule.max_realisations, 0));
  if (precision_state(values, rule) != PrecisionState::More) return run;
  const Estimate e = estimate(values);
  if (e.n < 2 || !std::isfinite(e.sd)) return std::max(run + 1, std::min<std::size_t>(cap, rule.min_realisations));
  const int missing_after = e.missing;  // realisations that measured nothing stay in the count
  for (std::size_t n = run + 1; n < cap; ++n) {
    const int measured = static_cast<int>(n) - missing_after;
    if (measured < 2 || static_cast<int>(n) < rule.min_realisations) continue;
    const double t = gsl_cdf_tdist_Pinv(0.975, measured - 1);
    if (t * e.sd / std::sqrt(static_cast<double>(measured)) <= rule.relative_ci95 * std::fabs(e.mean)) return n;
  }
  return std::max(run, cap);
}

const char* precision_state_name(PrecisionState s) {
  switch (s) {
    case PrecisionState::Reached:
      return "reached";
    case PrecisionState::Capped:
      return "capped";
    default:
      return "more";
  }
}

std::vector<std::uint64_t> consecutive_seeds(std::uint64_t first, int count) {
  std::vector<std::uint64_t> s;
  for (int k = 0; k < count; ++k) s.push_back(first + static_cast<std::uint64_t>(k));
  return s;
}

namespace {
// y(x) by linear interpolation within [xs.front(), xs.back()]; NaN outside.
double interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty() || !(x >= xs.front() && x <= xs.back())) return NAN;
  const auto it = std::lower_bound(xs.begin(), xs.end(), x);
  const std::size_t j = static_cast<std::size_t>(it - xs.begin());
  if (xs[j] == x || j == 0) return ys[j];
  const double w = (x - xs[j - 1]) / (xs[j] - xs[j - 1]);
  return ys[j - 1] + w * (ys[j] - ys[j - 1]);
}
}  // namespace

Band band_on_grid(const std::vector<std::vector<double>>& xs, const std::vector<std::vector<double>>& ys,
                  const std::vector<double>& grid, double confidence) {
  Band b;
  b.x = grid;
  std::vector<double> at(xs.size());
  for (double x : grid) {
    for (std::size_t k = 0; k < xs.size(); ++k) at[k] = interpolate(xs[k], ys[k], x);
    const Estimate e = estimate(at, confidence);
    b.mean.push_back(e.mean), b.lo.push_back(e.lo), b.hi.push_back(e.hi), b.n.push_back(e.n);
  }
  return b;
}

std::vector<double> uniform_grid(double lo, double hi, int points) {
  std::vector<double> g;
  for (int k = 0; k < points; ++k) g.push_back(points > 1 ? lo + (hi - lo) * k / (points - 1) : lo);
  return g;
}

}  // namespace demcal::calib
