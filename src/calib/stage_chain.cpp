// SPDX-License-Identifier: GPL-3.0-or-later
#include "calib/stage_chain.hpp"

#include <gsl/gsl_cdf.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>

namespace demcal::calib {

namespace {

struct Pairs {
  int n = 0;
  double mean = 0.0, sd = 0.0;
};
Pairs paired_difference(const std::vector<double>& end, const std::vector<double>& ref) {
  std::vector<double> d;
  for (std::size_t k = 0; k < std::min(end.size(), ref.size()); ++k)
    if (std::isfinite(end[k]) && std::isfinite(ref[k])) d.push_back(end[k] - ref[k]);
  Pairs p;
  p.n = static_cast<int>(d.size());
  if (p.n == 0) return p;
  for (double v : d) p.mean += v;
  p.mean /= p.n;
  if (p.n > 1) {
    double ss = 0;
    for (double v : d) ss += (v - p.mean) * (v - p.mean);
    p.sd = std::sqrt(ss / (p.n - 1));
  }
  return p;
}

// The outline of {Q <= threshold} in the unit square along 360 rays from (u0, v0): on each ray the
// first crossing (bisected), or the square's edge.
std::vector<std::pair<double, double>> ray_outline(const std::function<double(double, double)>& Q, double threshold,
                                                   double u0, double v0) {
  std::vector<std::pair<double, double>> out;
  constexpr int rays = 360;
  for (int k = 0; k <= rays; ++k) {
    const double th = 2 * M_PI * (k % rays) / rays, du = std::cos(th), dv = std::sin(th);
    double to_edge = INFINITY;  // the distance to the square's edge along the ray
    if (du > 0) to_edge = std::min(to_edge, (1 - u0) / du);
    if (du < 0) to_edge = std::min(to_edge, -u0 / du);
    if (dv > 0) to_edge = std::min(to_edge, (1 - v0) / dv);
    if (dv < 0) to_edge = std::min(to_edge, -v0 / dv);
    double inside = 0, outside = -1;
    constexpr int steps = 400;
    for (int s = 1; s <= steps; ++s) {
      const double t = to_edge * s / steps;
      if (Q(u0 + t * du, v0 + t * dv) > threshold) {
        outside = t;
        break;
      }
      inside = t;
    }
    if (outside > 0)
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (inside + outside);
        (Q(u0 + mid * du, v0 + mid * dv) > threshold ? outside : inside) = mid;
      }
    out.emplace_back(u0 + inside * du, v0 + inside * dv);
  }
  return out;
}

}  // namespace

ChainedRoot chain_root(double value, double own_lo, double own_hi, double slope, double slope_se,
                       const std::vector<CarryEnds>& carries, double confidence, double range_lo, double range_hi) {
  ChainedRoot r;
  r.value = value, r.own_lo = own_lo, r.own_hi = own_hi;
  if (!(slope != 0) || !std::isfinite(slope)) {
    r.note = "the stage's line has no slope: its root cannot move with an earlier parameter";
    return r;
  }
  double down2 = (value - own_lo) * (value - own_lo), up2 = (own_hi - value) * (own_hi - value);
  for (const CarryEnds& e : carries) {
    Carried c;
    c.name = e.name, c.value = e.value, c.lo = e.lo, c.hi = e.hi, c.identified = e.identified;
    const Pairs lo = paired_difference(e.at_lo, e.ref), hi = paired_difference(e.at_hi, e.ref);
    c.pairs = std::min(lo.n, hi.n);
    if (c.pairs < 2) {
      r.note = "fewer than 2 paired seeds at the ends of " + e.name + "'s interval";
      return r;
    }
    const double rel = slope_se / std::fabs(slope);
    c.shift_lo = -lo.mean / slope, c.shift_hi = -hi.mean / slope;
    c.shift_lo_se = std::hypot(lo.sd / std::sqrt(lo.n) / std::fabs(slope), c.shift_lo * rel);
    c.shift_hi_se = std::hypot(hi.sd / std::sqrt(hi.n) / std::fabs(slope), c.shift_hi * rel);
    if (e.hi > e.lo) {
      c.dA_dp = (hi.mean - lo.mean) / (e.hi - e.lo);
      // the two ends share their reference seeds: the difference of the ends is paired too
      const Pairs ends = paired_difference(e.at_hi, e.at_lo);
      c.dA_dp_se = ends.sd / std::sqrt(std::max(1, ends.n)) / (e.hi - e.lo);
      c.dx_dp = (c.shift_hi - c.shift_lo) / (e.hi - e.lo);
    }
    const double t = gsl_cdf_tdist_Pinv(0.5 * (1 + confidence), c.pairs - 1);
    const double noise = t * std::max(c.shift_lo_se, c.shift_hi_se);
    const double below = std::max({0.0, -c.shift_lo, -c.shift_hi}), above = std::max({0.0, c.shift_lo, c.shift_hi});
    c.down = std::hypot(below, noise), c.up = std::hypot(above, noise);
    down2 += c.down * c.down, up2 += c.up * c.up;
    r.carried.push_back(c);
  }
  r.lo = std::clamp(value - std::sqrt(down2), range_lo, range_hi);
  r.hi = std::clamp(value + std::sqrt(up2), range_lo, range_hi);
  r.ok = true;
  return r;
}

double AngleModel::var_at(double p1, double p2) const {
  const double g[3] = {1.0, p1, p2};
  double v = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v += g[i] * cov[i][j] * g[j];
  return std::max(0.0, v);
}

AngleModel fit_angle_model(const std::vector<PlanePoint>& points, double target, double target_sd) {
  AngleModel m;
  m.target = target, m.target_sd = target_sd;
  std::vector<PlanePoint> pts;
  for (const auto& p : points)
    if (std::isfinite(p.y) && std::isfinite(p.p1) && std::isfinite(p.p2)) pts.push_back(p);
  if (pts.empty()) return m;
  // the columns that vary (a parameter held at one value is not in the model)
  std::vector<int> cols = {0};
  for (int k : {1, 2}) {
    const double first = k == 1 ? pts.front().p1 : pts.front().p2;
    if (std::any_of(pts.begin(), pts.end(), [&](const PlanePoint& p) { return (k == 1 ? p.p1 : p.p2) != first; }))
      cols.push_back(k);
  }
  const int n = static_cast<int>(pts.size()), q = static_cast<int>(cols.size());
  m.n = n, m.dof = n - q;
  if (q < 2 || m.dof < 1) return m;
  Eigen::MatrixXd X(n, q);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const double g[3] = {1.0, pts[i].p1, pts[i].p2};
    for (int j = 0; j < q; ++j) X(i, j) = g[cols[j]];
    y(i) = pts[i].y;
  }
  const Eigen::MatrixXd XtX = X.transpose() * X;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(XtX);
  if (!lu.isInvertible()) return m;
  const Eigen::VectorXd beta = lu.solve(X.transpose() * y);
  const double s2 = (y - X * beta).squaredNorm() / m.dof;
  const Eigen::MatrixXd cov = s2 * lu.inverse();
  for (int i = 0; i < q; ++i) {
    m.c[cols[i]] = beta(i);
    for (int j = 0; j < q; ++j) m.cov[cols[i]][cols[j]] = cov(i, j);
  }
  m.residual_sd = std::sqrt(s2);
  m.ok = true;
  return m;
}

JointRegion joint_region(const AngleModel& a, const AngleModel& b, double confidence, double lo1, double hi1,
                         double lo2, double hi2) {
  JointRegion r;
  if (!a.ok || !b.ok) {
    r.note = "an angle has too few seed points for its model";
    return r;
  }
  const double det = a.c[1] * b.c[2] - a.c[2] * b.c[1];
  if (!(std::fabs(det) > 1e-9 * (std::fabs(a.c[1] * b.c[2]) + std::fabs(a.c[2] * b.c[1])))) {
    r.note = "the two angles respond alike to both parameters: they do not fix them together";
    return r;
  }
  const double ra = a.target - a.c[0], rb = b.target - b.c[0];
  r.p1 = (ra * b.c[2] - a.c[2] * rb) / det;
  r.p2 = (a.c[1] * rb - ra * b.c[1]) / det;
  const int nu = std::min(a.dof, b.dof);
  r.threshold = 2 * gsl_cdf_fdist_Pinv(confidence, 2.0, nu);
  const auto Q = [&](double p1, double p2) {
    double q = 0;
    for (const AngleModel* m : {&a, &b}) {
      const double d = m->at(p1, p2) - m->target;
      q += d * d / (m->var_at(p1, p2) + m->target_sd * m->target_sd);
    }
    return q;
  };
  // the extent: a grid over the box
  constexpr int G = 400;
  bool any = false, edge = false;
  double cu = 0, cv = 0, qmin = INFINITY;
  for (int i = 0; i <= G; ++i)
    for (int j = 0; j <= G; ++j) {
      const double p1 = lo1 + (hi1 - lo1) * i / G, p2 = lo2 + (hi2 - lo2) * j / G, q = Q(p1, p2);
      if (q < qmin) qmin = q, cu = double(i) / G, cv = double(j) / G;
      if (q > r.threshold) continue;
      if (!any) r.p1_lo = r.p1_hi = p1, r.p2_lo = r.p2_hi = p2;
      any = true;
      r.p1_lo = std::min(r.p1_lo, p1), r.p1_hi = std::max(r.p1_hi, p1);
      r.p2_lo = std::min(r.p2_lo, p2), r.p2_hi = std::max(r.p2_hi, p2);
      edge = edge || i == 0 || j == 0 || i == G || j == G;
    }
  if (!any) {
    r.note = "no point of the search box fits both angles at this confidence";
    return r;
  }
  r.closed = !edge;
  constexpr int coarse = 60;
  for (int i = 0; i <= coarse; ++i)
    for (int j = 0; j <= coarse; ++j) {
      const double p1 = lo1 + (hi1 - lo1) * i / coarse, p2 = lo2 + (hi2 - lo2) * j / coarse;
      if (Q(p1, p2) <= r.threshold) r.inside.emplace_back(p1, p2);
    }
  // the boundary: rays from the answer (or the box's best point) in the box's unit square
  double u0 = (r.p1 - lo1) / (hi1 - lo1), v0 = (r.p2 - lo2) / (hi2 - lo2);
  if (!(u0 >= 0 && u0 <= 1 && v0 >= 0 && v0 <= 1)) u0 = cu, v0 = cv;
  r.boundary = ray_outline([&](double u, double v) { return Q(lo1 + (hi1 - lo1) * u, lo2 + (hi2 - lo2) * v); },
                           r.threshold, u0, v0);
  for (auto& [x, y] : r.boundary) x = lo1 + (hi1 - lo1) * x, y = lo2 + (hi2 - lo2) * y;
  r.ok = true;
  return r;
}

}  // namespace demcal::calib
