// SPDX-License-Identifier: GPL-3.0-or-later
#include "calib/minimum_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <gsl/gsl_cdf.h>

#include "core/stats.hpp"

namespace demcal::calib {

namespace {

// The points the parabola uses and its coefficients (c0 + c1 x + c2 x^2, weighted by 1 / noise).
struct Window {
  std::vector<MisfitPoint> used;
  Eigen::Vector3d c;
};

// The window: the q distinct values nearest the best (q = 5 where there are, at least 3). While
// its curvature is not resolved (c2 <= 2 standard errors of c2), the next nearest value joins:
// refinements clustered about the minimum, closer together than their noise can curve, left a
// window that could not tell a minimum from a slope though the coarse points around it could.
Window fit_window(const std::vector<MisfitPoint>& p, const std::vector<double>& all_x, double smallest,
                  bool noise_known, MinimumFit& f) {
  Window out;
  std::vector<MisfitPoint>& used = out.used;
  Eigen::Vector3d& c = out.c;
  for (std::size_t q = std::min<std::size_t>(5, all_x.size());; ++q) {
    used.clear();
    for (const auto& pt : p)
      if (std::find(all_x.begin(), all_x.begin() + static_cast<long>(q), pt.x) != all_x.begin() + static_cast<long>(q))
        used.push_back(pt);
    Eigen::MatrixXd A(used.size(), 3);
    Eigen::VectorXd y(used.size());
    for (std::size_t i = 0; i < used.size(); ++i) {
      const double w = 1.0 / (used[i].noise > 0 ? used[i].noise : smallest);
      A(i, 0) = w, A(i, 1) = w * used[i].x, A(i, 2) = w * used[i].x * used[i].x;
      y(i) = w * used[i].misfit;
    }
    c = A.colPivHouseholderQr().solve(y);
    f.values = static_cast<int>(q);
    if (q == all_x.size()) break;
    // the covariance's scale: the reduced chi^2 where it can be had (at least 1 with a known noise)
    double scale = 1.0;
    if (used.size() > 3) {
      const double red = (A * c - y).squaredNorm() / static_cast<double>(used.size() - 3);
      scale = noise_known ? std::max(1.0, red) : red;
    }
    const Eigen::Matrix3d ata = A.transpose() * A;
    const double se_c2 = std::sqrt(std::max(0.0, scale * ata.inverse()(2, 2)));
    if (c(2) > 2 * se_c2 && (noise_known || used.size() > 3)) break;
  }
  return out;
}

// Lack of fit: where the points scatter about the parabola by more than their noise (the misfit
// is not a parabola over these values, or the noise is under-stated), the noise is scaled by
// sqrt(chi^2 / dof), as a fit's parameter errors are; an unknown noise is taken from the scatter.
void scale_for_scatter(const Window& w, double smallest, bool noise_known, MinimumFit& f) {
  const std::vector<MisfitPoint>& used = w.used;
  const Eigen::Vector3d& c = w.c;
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
}

// The vertex and the range where the parabola lies within z noise of it, closed by the data on
// both sides, or the reason it is not identified.
void interval_of(const std::vector<MisfitPoint>& p, const Eigen::Vector3d& c, double lo, double hi, double z,
                 MinimumFit& f) {
  f.x = std::clamp(-c(1) / (2 * c(2)), lo, hi);
  f.floor = c(0) + c(1) * f.x + c(2) * f.x * f.x;
  // c2 (x - x*)^2 <= z s*  (about the unclipped vertex), intersected with the range
  const double vertex = -c(1) / (2 * c(2)), half = std::sqrt(z * f.noise / c(2));
  f.lo = std::max(lo, vertex - half), f.hi = std::min(hi, vertex + half);
  if (f.lo > f.hi) f.lo = f.hi = f.x;  // the vertex lies far outside the range
  const bool at_bound = vertex - half <= lo || vertex + half >= hi;
  // The parabola's interval must be closed by the data: on each side an evaluation beyond it whose
  // misfit lies above the threshold. A parabola widened over a steep side can curve where the
  // evaluations are flat, or extrapolate past the last one.
  const double threshold = f.floor + z * f.noise;
  bool closed_lo = false, closed_hi = false;
  for (const auto& q : p) {
    closed_lo = closed_lo || (q.x < f.lo && q.misfit > threshold);
    closed_hi = closed_hi || (q.x > f.hi && q.misfit > threshold);
  }
  const bool open = !at_bound && !(closed_lo && closed_hi);
  f.identified = !at_bound && !open && (f.hi - f.lo) < 0.5 * (hi - lo);
  const std::string fit_note = f.note.empty() ? "" : "; " + f.note;
  if (at_bound)
    f.note = "the interval reaches a bound of the search range: not identified there" + fit_note;
  else if (open)
    f.note = std::string("no evaluation ") + (closed_lo ? "above" : "below") +
             " the interval lies above the noise threshold: the data do not close it there; not identified" + fit_note;
  else if (!f.identified)
    f.note = "the interval spans more than half of the search range: not identified" + fit_note;
}

}  // namespace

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
  std::vector<double> all_x;
  for (const auto& q : p)
    if (std::find(all_x.begin(), all_x.end(), q.x) == all_x.end()) all_x.push_back(q.x);
  f.x = best.x, f.floor = best.misfit, f.noise = best.noise > 0 ? best.noise : smallest;
  f.lo = lo, f.hi = hi;
  if (all_x.size() < 3) {
    f.values = static_cast<int>(all_x.size());
    f.note = "fewer than 3 parameter values: no parabola";
    return f;
  }
  const Window w = fit_window(p, all_x, smallest, noise_known, f);
  const std::vector<MisfitPoint>& used = w.used;
  const Eigen::Vector3d& c = w.c;
  f.x_lo = f.x_hi = used.front().x;
  for (const auto& q : used) f.x_lo = std::min(f.x_lo, q.x), f.x_hi = std::max(f.x_hi, q.x);
  // The noise of the minimum, pooled over the evaluations the parabola uses (the root mean square
  // of their noises): one evaluation's standard error from a few seeds is itself uncertain by tens
  // of per cent, and a lucky small one made the interval narrow.
  if (noise_known) {
    double sum2 = 0;
    int n = 0;
    for (const auto& q : used)
      if (q.noise > 0) sum2 += q.noise * q.noise, ++n;
    if (n > 0) f.noise = std::sqrt(sum2 / n);
  }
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
  scale_for_scatter(w, smallest, noise_known, f);
  interval_of(p, c, lo, hi, z, f);
  return f;
}

double RealisationSpread::planned_half_width(double seed_factor, int lab_n) const {
  if (!(sd >= 0) || seeds < 2) return NAN;
  const double lab = lab_n > 0 ? 1.0 / lab_n : 0.0;
  return t * sd * std::sqrt(lab + 1.0 / (seed_factor * seeds));
}

RealisationSpread realisation_spread(const std::vector<std::vector<MisfitPoint>>& per_seed, double lo, double hi,
                                     int lab_realisations, double confidence) {
  RealisationSpread r;
  r.lab_realisations = std::max(0, lab_realisations);
  for (const auto& curve : per_seed) {
    const MinimumFit f = fit_minimum(curve, lo, hi);
    double x = f.x;  // the parabola's minimiser where it curves upwards, else the seed's best value
    if (!(f.ok && f.c2 > 0)) {
      double best = INFINITY;
      for (const auto& q : curve)
        if (std::isfinite(q.misfit) && q.misfit < best) best = q.misfit, x = q.x;
      if (!std::isfinite(best)) continue;
    }
    r.answers.push_back(std::clamp(x, lo, hi));
  }
  r.seeds = static_cast<int>(r.answers.size());
  if (r.seeds < 2) return r;
  r.sd = sample_stats(r.answers).sd;
  r.t = gsl_cdf_tdist_Pinv(0.5 * (1 + confidence), r.seeds - 1);
  r.half = r.planned_half_width(1.0, r.lab_realisations);
  return r;
}

MinimumFit with_lab_realisation(const MinimumFit& sim, const RealisationSpread& s, double lo, double hi) {
  MinimumFit f = sim;
  if (!sim.ok) return f;
  auto add = [&f](const std::string& n) { f.note += (f.note.empty() ? "" : "; ") + n; };
  if (!(s.half >= 0)) {
    add("one seed: the lab realisation's spread is unknown, the interval counts the simulations only");
    return f;
  }
  f.lo = std::max(lo, std::min(sim.lo, sim.x - s.half));
  f.hi = std::min(hi, std::max(sim.hi, sim.x + s.half));
  if (f.identified && f.hi - f.lo > 0.5 * (hi - lo)) {
    f.identified = false;
    add("not identified by this measurement: with the lab's own realisation spread the interval spans more than half "
        "the range");
  }
  return f;
}

}  // namespace demcal::calib
