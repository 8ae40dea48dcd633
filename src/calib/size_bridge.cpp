// SPDX-License-Identifier: GPL-3.0-or-later
#include "calib/size_bridge.hpp"

#include <algorithm>
#include <cmath>

namespace demcal::calib {

namespace {

constexpr double kZ = 1.959964;

// se_sim from the line's var(B), with Delta from its B
double sim_se(double var_b, double b, const RootFit& fit, double x_fit, double x_lab, double& delta, double& se_delta,
              double& se_fit_sim) {
  delta = b * (x_lab - x_fit);
  se_delta = std::fabs(x_lab - x_fit) * std::sqrt(std::max(0.0, var_b));
  const double s = fit.slope, se_s = std::sqrt(std::max(0.0, fit.var_slope));
  se_fit_sim = fit.sim_bounded ? 0.5 * (fit.sim_hi - fit.sim_lo) / kZ : NAN;
  return std::sqrt(se_fit_sim * se_fit_sim + std::pow(se_delta / s, 2) + std::pow(delta * se_s / (s * s), 2));
}

}  // namespace

BridgeFit bridge_fit(const std::vector<SeedPoints>& at, const RootFit& fit, double value, double x_fit, double x_lab,
                     double range_lo, double range_hi) {
  BridgeFit r;
  r.x_fit = x_fit, r.x_lab = x_lab;
  r.line = fit_seed_line(at);
  if (at.size() < 2 || r.line.n < 3) {
    r.note = "fewer than two sizes with results: no extrapolation";
    return r;
  }
  if (!fit.ok || fit.slope == 0) {
    r.note = "the fit's own line has no slope: the size shift cannot be turned into the parameter";
    return r;
  }
  const SeedLine& l = r.line;
  r.aor_lab = l.at(x_lab), r.band_lab = l.t(0.95) * l.sd_at(x_lab);
  r.se_sim = sim_se(l.var_b, l.b, fit, x_fit, x_lab, r.delta, r.se_delta, r.se_fit_sim);
  r.se_pile = std::sqrt(l.s2) / std::fabs(fit.slope);
  r.value_lab = std::clamp(value - r.delta / fit.slope, range_lo, range_hi);
  r.sim_half = kZ * r.se_sim, r.total_half = kZ * std::hypot(r.se_sim, r.se_pile);
  r.sim_lo = std::max(range_lo, r.value_lab - r.sim_half), r.sim_hi = std::min(range_hi, r.value_lab + r.sim_half);
  r.lo = std::max(range_lo, r.value_lab - r.total_half), r.hi = std::min(range_hi, r.value_lab + r.total_half);
  r.identified = std::isfinite(r.total_half) && r.lo > range_lo && r.hi < range_hi;
  r.ok = true;
  return r;
}

double planned_sim_half(const std::vector<SeedPoints>& at, const RootFit& fit, double x_fit, double x_lab, double x_new,
                        int more_seeds) {
  const SeedLine l = fit_seed_line(at);
  if (l.n < 3 || !fit.ok || fit.slope == 0) return INFINITY;
  double n = 0, sx = 0, sxx = 0;
  for (const auto& p : at)
    for (double y : p.y)
      if (std::isfinite(y)) n += 1, sx += p.x, sxx += p.x * p.x;
  n += more_seeds, sx += more_seeds * x_new, sxx += more_seeds * x_new * x_new;
  const double Sxx = sxx - sx * sx / n;
  if (!(Sxx > 0)) return INFINITY;
  double delta = 0, se_delta = 0, se_fit_sim = 0;
  return kZ * sim_se(l.s2 / Sxx, l.b, fit, x_fit, x_lab, delta, se_delta, se_fit_sim);
}

}  // namespace demcal::calib
