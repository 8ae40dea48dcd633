// SPDX-License-Identifier: GPL-3.0-or-later
#include "calib/minimum_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace demcal::calib {

MinimumFit fit_minimum(const std::vector<MisfitPoint>& pts, double lo, double hi, double z) {
  MinimumFit f;
  std::vector<MisfitPoint> p;
  for (const auto& q : pts)
    if (std::isfinite(q.misfit)) p.push_back(q);
  if (p.empty()) {
    f.note = "no evaluation to fit";
    return f;
  }
  const auto best = *std::min_element(p.begin(), p.end(), [](auto& a, auto& b) { return a.misfit < b.misfit; });
  double smallest = std::numeric_limits<double>::infinity();
  for (const auto& q : p)
    if (q.noise > 0) smallest = std::min(smallest, q.noise);
  // No noise known (one seed per candidate: no spread to take a standard error from): the scatter
  // about the parabola is the only estimate, and without a spare point there is none.
  const bool noise_known = std::isfinite(smallest);
  if (!noise_known) smallest = 1.0;
  std::sort(p.begin(), p.end(), [&](auto& a, auto& b) { return std::fabs(a.x - best.x) < std::fabs(b.x - best.x); });
  std::vector<double> xs;
  std::vector<MisfitPoint> used;
  for (const auto& q : p) {
    if (std::find(xs.begin(), xs.end(), q.x) == xs.end()) {
      if (xs.size() == 5) break;
      xs.push_back(q.x);
    }
    used.push_back(q);
  }
  f.values = static_cast<int>(xs.size());
  f.x_lo = *std::min_element(xs.begin(), xs.end()), f.x_hi = *std::max_element(xs.begin(), xs.end());
  f.x = best.x, f.floor = best.misfit, f.noise = best.noise > 0 ? best.noise : smallest;
  f.lo = lo, f.hi = hi;
  if (xs.size() < 3) {
    f.note = "fewer than 3 parameter values: no parabola";
    return f;
  }
  Eigen::MatrixXd A(used.size(), 3);
  Eigen::VectorXd y(used.size());
  for (std::size_t i = 0; i < used.size(); ++i) {
    const double w = 1.0 / (used[i].noise > 0 ? used[i].noise : smallest);
    A(i, 0) = w, A(i, 1) = w * used[i].x, A(i, 2) = w * used[i].x * used[i].x;
    y(i) = w * used[i].misfit;
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(y);
  f.ok = true;
  f.c0 = c(0), f.c1 = c(1), f.c2 = c(2);
  if (!(c(2) > 0)) {
    f.note = "the misfit does not curve upwards near its minimum: flat or noisy; not identified";
    return f;
  }
  if (!noise_known && used.size() <= 3) {
    f.x = std::clamp(-c(1) / (2 * c(2)), lo, hi);
    f.floor = c(0) + c(1) * f.x + c(2) * f.x * f.x;
    f.noise = NAN;
    f.note =
        "the misfit's noise is unknown (one seed per candidate) and no point is spare to estimate it from "
        "the scatter: not identified (use two or more seeds, or more evaluations)";
    return f;
  }
  // lack of fit: where the points scatter about the parabola by more than their noise (the misfit
  // is not a parabola over these values, or the noise is under-stated), the noise is scaled by
  // sqrt(chi^2 / dof), as a fit's parameter errors are
  if (used.size() > 3) {
    double chi2 = 0;
    for (const auto& q : used) {
      const double r = (q.misfit - (c(0) + c(1) * q.x + c(2) * q.x * q.x)) / (q.noise > 0 ? q.noise : smallest);
      chi2 += r * r;
    }
    const double red = chi2 / static_cast<double>(used.size() - 3);
    if (!noise_known) {
      f.noise = std::sqrt(red);
      f.note =
          "the misfit's noise is unknown (one seed per candidate): taken from the scatter about the parabola "
          "(" +
          std::to_string(used.size() - 3) + " degrees of freedom)";
    } else if (red > 1) {
      f.noise *= std::sqrt(red);
      f.note = "lack of fit: the noise is scaled by sqrt(chi^2 / dof) = " + std::to_string(std::sqrt(red));
    }
  }
  f.x = std::clamp(-c(1) / (2 * c(2)), lo, hi);
  f.floor = c(0) + c(1) * f.x + c(2) * f.x * f.x;
  // c2 (x - x*)^2 <= z s*  (about the unclipped vertex), intersected with the range
  const double vertex = -c(1) / (2 * c(2)), half = std::sqrt(z * f.noise / c(2));
  f.lo = std::max(lo, vertex - half), f.hi = std::min(hi, vertex + half);
  if (f.lo > f.hi) f.lo = f.hi = f.x;  // the vertex lies far outside the range
  const bool at_bound = vertex - half <= lo || vertex + half >= hi;
  f.identified = !at_bound && (f.hi - f.lo) < 0.5 * (hi - lo);
  const std::string fit_note = f.note.empty() ? "" : "; " + f.note;
  if (at_bound)
    f.note = "the interval reaches a bound of the search range: not identified there" + fit_note;
  else if (!f.identified)
    f.note = "the interval spans more than half of the search range: not identified" + fit_note;
  return f;
}

}  // namespace demcal::calib
