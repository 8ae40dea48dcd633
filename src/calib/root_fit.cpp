// SPDX-License-Identifier: GPL-3.0-or-later
#include "calib/root_fit.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace demcal::calib {

namespace {

// OLS of every finite seed value of the chosen evaluations.
SeedLine fit_line(const std::vector<const SeedPoints*>& evs) {
  SeedLine l;
  double sx = 0, sy = 0;
  for (const auto* e : evs)
    for (double y : e->y)
      if (std::isfinite(y)) sx += e->x, sy += y, ++l.n;
  if (l.n < 3) return l;
  const double mx = sx / l.n, my = sy / l.n;
  double sxx = 0, sxy = 0;
  for (const auto* e : evs)
    for (double y : e->y)
      if (std::isfinite(y)) sxx += (e->x - mx) * (e->x - mx), sxy += (e->x - mx) * (y - my);
  if (!(sxx > 0)) return l;
  l.b = sxy / sxx;
  l.a = my - l.b * mx;
  double rss = 0;
  for (const auto* e : evs)
    for (double y : e->y)
      if (std::isfinite(y)) rss += (y - l.a - l.b * e->x) * (y - l.a - l.b * e->x);
  l.s2 = rss / (l.n - 2);
  l.var_b = l.s2 / sxx;
  l.var_a = l.s2 * (1.0 / l.n + mx * mx / sxx);
  l.cov = -mx * l.s2 / sxx;
  return l;
}

// The seed points of the m distinct x values nearest `centre` (all of them where there are fewer).
std::vector<const SeedPoints*> nearest(const std::vector<SeedPoints>& evs, double centre, std::size_t m = 5) {
  std::map<double, std::vector<const SeedPoints*>> by_x;
  for (const auto& e : evs)
    if (std::any_of(e.y.begin(), e.y.end(), [](double y) { return std::isfinite(y); })) by_x[e.x].push_back(&e);
  std::vector<double> xs;
  for (const auto& [x, v] : by_x) xs.push_back(x);
  std::sort(xs.begin(), xs.end(), [&](double p, double q) { return std::fabs(p - centre) < std::fabs(q - centre); });
  if (xs.size() > m) xs.resize(m);
  std::vector<const SeedPoints*> out;
  for (double x : xs)
    for (const auto* e : by_x[x]) out.push_back(e);
  return out;
}

// Fieller's set {x : (a + b x - T)^2 <= t^2 [var(a) + 2 x cov + x^2 var(b) + var_T]}: bounded when
// A x^2 + B x + C <= 0 has A > 0 and real roots.
struct Interval {
  bool bounded = false;
  double lo = 0, hi = 0;
};
Interval fieller(const SeedLine& l, double T, double var_T, double t) {
  const double t2 = t * t, A = l.b * l.b - t2 * l.var_b, B = 2 * (l.b * (l.a - T) - t2 * l.cov),
               C = (l.a - T) * (l.a - T) - t2 * (l.var_a + var_T);
  double disc = B * B - 4 * A * C;
  if (disc < 0 && disc > -1e-9 * B * B) disc = 0;  // a noiseless line: round-off of a zero-width interval
  if (!(A > 0) || disc < 0) return {};
  return {true, (-B - std::sqrt(disc)) / (2 * A), (-B + std::sqrt(disc)) / (2 * A)};
}

}  // namespace

SeedLine fit_seed_line(const std::vector<SeedPoints>& points) {
  std::vector<const SeedPoints*> all;
  for (const auto& p : points) all.push_back(&p);
  return fit_line(all);
}

double SeedLine::t(double confidence) const {
  return n > 2 ? gsl_cdf_tdist_Pinv(0.5 * (1 + confidence), n - 2) : INFINITY;
}

double RootFit::planned_half_width(double seed_factor, int lab_n) const {
  if (!ok || slope == 0) return INFINITY;
  const double x = root, line = (var_intercept + 2 * x * cov_intercept_slope + x * x * var_slope) / seed_factor;
  const double own2 = target_sd * target_sd - lab_sd * lab_sd;  // s_m^2
  const double lab2 = lab_n > 0 ? residual_sd * residual_sd / lab_n : 0.0;
  return t_quantile / std::fabs(slope) * std::sqrt(std::max(0.0, line + own2 + lab2));
}

// The line of the seed points of the values nearest the root: the m = 5 nearest the evaluation whose
// mean is nearest the target, re-centred once on the fitted root, then widened one value at a time
// while the slope is not significant. `used` gets the seed points of the window.
static SeedLine window_line(const std::vector<SeedPoints>& evs, double T, double confidence, double range_lo,
                            double range_hi, std::vector<const SeedPoints*>& used) {
  double centre = 0.5 * (range_lo + range_hi);
  {  // start from the evaluation whose mean is nearest the target
    double best = INFINITY;
    for (const auto& e : evs) {
      double s = 0;
      int n = 0;
      for (double y : e.y)
        if (std::isfinite(y)) s += y, ++n;
      if (n && std::fabs(s / n - T) < best) best = std::fabs(s / n - T), centre = e.x;
    }
  }
  SeedLine l;
  for (int pass = 0; pass < 2; ++pass) {
    used = nearest(evs, centre);
    l = fit_line(used);
    if (l.n < 3 || l.b == 0) break;
    centre = std::clamp((T - l.a) / l.b, range_lo, range_hi);
  }
  // Evaluations clustered at the root (the final points) pin the line's level but not its slope:
  // while the slope is not significant, the window takes in the next nearest value, one at a time.
  const auto significant = [&](const SeedLine& q) {
    if (q.n < 3 || q.b == 0) return false;
    const double t = gsl_cdf_tdist_Pinv(0.5 * (1 + confidence), q.n - 2);
    return q.b * q.b - t * t * q.var_b > 0;
  };
  std::size_t distinct = 0;
  {
    std::vector<double> xs;
    for (const auto& e : evs)
      if (std::any_of(e.y.begin(), e.y.end(), [](double y) { return std::isfinite(y); })) xs.push_back(e.x);
    std::sort(xs.begin(), xs.end());
    distinct = static_cast<std::size_t>(std::unique(xs.begin(), xs.end()) - xs.begin());
  }
  for (std::size_t m = 6; m <= distinct && !significant(l); ++m) {
    used = nearest(evs, centre, m);
    l = fit_line(used);
  }
  return l;
}

double photo_view_error(const std::vector<double>& flank_sds, int views) {
  double sum = 0.0;
  int n = 0;
  for (double s : flank_sds)
    if (std::isfinite(s)) sum += s * s, ++n;
  if (n == 0 || views < 1) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(sum / n * (0.5 - 0.5 / views));
}

PhotoError photo_error(const std::vector<double>& flank_sds, int views, double own_sd) {
  PhotoError e;
  e.sd = own_sd;
  double var = 0.0;
  for (double s : flank_sds)
    if (std::isfinite(s)) var += s * s, ++e.piles;
  if (e.piles == 0 || views < 1) return e;
  var /= e.piles;
  e.flank_sd = std::sqrt(var);
  const double nu = static_cast<double>(e.piles) * (2 * views - 1);
  e.F = var > 0 ? 2 * own_sd * own_sd / var : INFINITY;
  e.F99 = gsl_cdf_fdist_Pinv(0.99, 1.0, nu);
  if (e.F > e.F99) {
    e.dof = 1.0;
    return e;
  }
  e.pooled = true, e.sd = photo_view_error(flank_sds, views), e.dof = nu;
  return e;
}

RootFit fit_root(const std::vector<SeedPoints>& evs, double T, double sT, double confidence, double range_lo,
                 double range_hi, int lab_n, double sT_dof) {
  RootFit r;
  std::vector<const SeedPoints*> used;
  const SeedLine l = window_line(evs, T, confidence, range_lo, range_hi, used);
  r.points = l.n;
  r.values = 0;
  r.x_lo = INFINITY, r.x_hi = -INFINITY;
  for (std::size_t k = 0; k < used.size(); ++k) {
    r.values += k == 0 || used[k]->x != used[k - 1]->x;
    r.x_lo = std::min(r.x_lo, used[k]->x), r.x_hi = std::max(r.x_hi, used[k]->x);
  }
  if (l.n < 3 || l.b == 0) {
    r.note = "too few evaluations for a line (need 2 distinct values and 3 seed points)";
    r.lo = range_lo, r.hi = range_hi;
    return r;
  }
  r.ok = true;
  r.intercept = l.a, r.slope = l.b, r.residual_sd = std::sqrt(l.s2);
  r.root = (T - l.a) / l.b;
  const double t = l.n > 2 ? gsl_cdf_tdist_Pinv(0.5 * (1 + confidence), l.n - 2) : INFINITY;
  r.var_intercept = l.var_a, r.var_slope = l.var_b, r.cov_intercept_slope = l.cov, r.t_quantile = t;
  r.lab_realisations = std::max(0, lab_n);
  r.lab_sd = r.lab_realisations > 0 ? std::sqrt(l.s2 / r.lab_realisations) : 0.0;
  r.target_sd = std::sqrt(sT * sT + r.lab_sd * r.lab_sd);
  // an s_m with degrees of freedom of its own: Welch-Satterthwaite's for the sum of the parts that
  // scale with the residual variance (n - 2) and s_m^2 (sT_dof), at the root
  auto quantile = [&](double lab_var) {
    if (!(sT_dof > 0) || sT == 0.0) return t;
    const double x = r.root, from_line = l.var_a + 2 * x * l.cov + x * x * l.var_b + lab_var, m = sT * sT;
    const double nu = (from_line + m) * (from_line + m) / (from_line * from_line / (l.n - 2) + m * m / sT_dof);
    return gsl_cdf_tdist_Pinv(0.5 * (1 + confidence), nu);
  };
  const Interval sim = fieller(l, T, sT * sT, quantile(0.0));
  r.sim_bounded = sim.bounded, r.sim_lo = sim.bounded ? sim.lo : range_lo, r.sim_hi = sim.bounded ? sim.hi : range_hi;
  const Interval all = fieller(l, T, r.target_sd * r.target_sd, quantile(r.lab_sd * r.lab_sd));
  if (!all.bounded) {
    r.note = "the slope is not significant at this level: the data do not identify the root";
    r.lo = range_lo, r.hi = range_hi;
    return r;
  }
  r.bounded = true;
  r.lo = all.lo, r.hi = all.hi;
  if (r.root < range_lo || r.root > range_hi) r.note = "the root lies outside the search range (extrapolated)";
  if (r.hi < range_lo || r.lo > range_hi) {  // wholly outside: kept as it is, and said
    r.note = "the root and its interval lie outside the search range (extrapolated)";
  } else if (r.lo < range_lo || r.hi > range_hi) {
    if (r.note.empty()) r.note = "the interval reaches a bound of the search range (clipped)";
    r.lo = std::max(r.lo, range_lo), r.hi = std::min(r.hi, range_hi);
  }
  if (r.sim_bounded) r.sim_lo = std::max(r.sim_lo, range_lo), r.sim_hi = std::min(r.sim_hi, range_hi);
  return r;
}

}  // namespace demcal::calib
