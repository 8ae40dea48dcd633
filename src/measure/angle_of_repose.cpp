// SPDX-License-Identifier: GPL-3.0-or-later
#include "measure/angle_of_repose.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace demcal::measure {

namespace {

constexpr double kDeg = 180.0 / M_PI;

// Least-squares slope of y on x (GSL); false when there are fewer than 3 points or they span less
// than `min_span` in x (the rounded end of a single sphere is not a flank).
bool fit_slope(const std::vector<double>& x, const std::vector<double>& y, double& slope, double min_span = 0.0,
               double* intercept = nullptr) {
  if (x.size() < 3) return false;
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  if (*hi - *lo < min_span) return false;
  double c0, c1, cov00, cov01, cov11, sumsq;
  gsl_fit_linear(x.data(), 1, y.data(), 1, x.size(), &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  slope = c1;
  if (intercept) *intercept = c0;
  return std::isfinite(c1);
}

AngleEstimate summarise(const std::vector<double>& deg) {
  AngleEstimate e;
  e.samples = static_cast<int>(deg.size());
  if (deg.empty()) return e;
  double m = 0;
  for (double d : deg) m += d;
  m /= deg.size();
  double v = 0;
  for (double d : deg) v += (d - m) * (d - m);
  e.mean_deg = m;
  e.spread_deg = deg.size() > 1 ? std::sqrt(v / (deg.size() - 1)) : 0.0;
  return e;
}

// Highest silhouette point per pixel column for the view along direction (cos a, sin a) rotated
// by 90 degrees: u is the horizontal image coordinate. Columns nobody covers hold -inf.
std::vector<double> top_edge(const PileParticles& p, const Vec3& c, double angle, double pixel, double u_min,
                             int columns) {
  std::vector<double> top(columns, -std::numeric_limits<double>::infinity());
  const double cu = std::cos(angle), su = std::sin(angle);
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const double u = (p.x[i].x - c.x) * cu + (p.x[i].y - c.y) * su;
    const double z = p.x[i].z - c.z, r = p.radius[i];
    const int k0 = std::max(0, static_cast<int>(std::floor((u - r - u_min) / pixel)));
    const int k1 = std::min(columns - 1, static_cast<int>(std::floor((u + r - u_min) / pixel)));
    for (int k = k0; k <= k1; ++k) {
      const double du = u_min + (k + 0.5) * pixel - u;
      if (du * du < r * r) top[k] = std::max(top[k], z + std::sqrt(r * r - du * du));
    }
  }
  return top;
}

}  // namespace

namespace {

void check_pile_options(const PileParticles& pile, const AngleOfReposeOptions& o) {
  const std::size_t n = pile.x.size();
  if (n == 0 || pile.radius.size() != n) throw InputError("angle of repose: the pile has no particles");
  if (o.sectors < 1 || o.views < 1) throw InputError("angle of repose: sectors and views must be >= 1");
  if (!(o.band_lo >= 0 && o.band_lo < o.band_hi && o.band_hi <= 1))
    throw InputError("angle of repose: need 0 <= band_lo < band_hi <= 1");
  const Vec3 c = o.axis_point;
  if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
    throw InputError("angle of repose: the axis point must be finite (got " + std::to_string(c.x) + ", " +
                     std::to_string(c.y) + ", " + std::to_string(c.z) + ")");
  if (!(o.bin_width >= 0) || !(o.pixel >= 0) || !std::isfinite(o.bin_width) || !std::isfinite(o.pixel))
    throw InputError("angle of repose: bin_width and pixel must be finite and >= 0 (0 = from the grain size)");
}

// 1. Profile: highest top per (sector, radial bin), a line through each sector's tops in the band.
AngleEstimate profile_angle(const PileParticles& pile, const AngleOfReposeOptions& o, const std::vector<double>& rho,
                            double pile_radius, double bw, double lo, double hi) {
  const std::size_t n = pile.x.size();
  const Vec3 c = o.axis_point;
  const int bins = static_cast<int>(std::ceil(pile_radius / bw)) + 1;
  std::vector<double> top(static_cast<std::size_t>(o.sectors) * bins, -1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = std::atan2(pile.x[i].y - c.y, pile.x[i].x - c.x) + M_PI;
    const int s = std::min(o.sectors - 1, static_cast<int>(phi / (2 * M_PI) * o.sectors));
    const int b = std::min(bins - 1, static_cast<int>(rho[i] / bw));
    double& t = top[static_cast<std::size_t>(s) * bins + b];
    t = std::max(t, pile.x[i].z + pile.radius[i] - c.z);
  }
  std::vector<double> deg;
  for (int s = 0; s < o.sectors; ++s) {
    std::vector<double> xs, ys;
    for (int b = 0; b < bins; ++b) {
      const double t = top[static_cast<std::size_t>(s) * bins + b];
      if (t >= lo && t <= hi) {
        xs.push_back((b + 0.5) * bw);
        ys.push_back(t);
      }
    }
    double slope;
    if (fit_slope(xs, ys, slope, 2 * bw)) deg.push_back(std::atan(-slope) * kDeg);
  }
  return summarise(deg);
}

// 3. Silhouette: top edge per pixel column, left and right flanks, `views` directions.
void silhouette_angle(const PileParticles& pile, const AngleOfReposeOptions& o, double pixel, double mean_d, double lo,
                      double hi, AngleOfRepose& out) {
  const Vec3 c = o.axis_point;
  const double u_min = -out.pile_radius - pixel;
  const int columns = static_cast<int>(std::ceil(2 * (out.pile_radius + pixel) / pixel));
  std::vector<double> deg;
  for (int v = 0; v < o.views; ++v) {
    const double angle = M_PI * v / o.views;
    const std::vector<double> top = top_edge(pile, c, angle, pixel, u_min, columns);
    std::vector<double> xl, yl, xr, yr;
    for (int k = 0; k < columns; ++k) {
      if (!(top[k] >= lo && top[k] <= hi)) continue;
      const double u = u_min + (k + 0.5) * pixel;
      (u < 0 ? xl : xr).push_back(u);
      (u < 0 ? yl : yr).push_back(top[k]);
    }
    double slope, a;
    if (fit_slope(xl, yl, slope, 3 * mean_d, &a)) {
      deg.push_back(std::atan(slope) * kDeg);
      out.silhouette_flanks.push_back(
          {angle, *std::min_element(xl.begin(), xl.end()), *std::max_element(xl.begin(), xl.end()), a, slope});
    }
    if (fit_slope(xr, yr, slope, 3 * mean_d, &a)) {
      deg.push_back(std::atan(-slope) * kDeg);
      out.silhouette_flanks.push_back(
          {angle, *std::min_element(xr.begin(), xr.end()), *std::max_element(xr.begin(), xr.end()), a, slope});
    }
  }
  out.silhouette = summarise(deg);
}

}  // namespace

AngleOfRepose angle_of_repose(const PileParticles& pile, const AngleOfReposeOptions& o) {
  const std::size_t n = pile.x.size();
  check_pile_options(pile, o);
  const Vec3 c = o.axis_point;
  double mean_d = 0;
  for (double r : pile.radius) mean_d += 2 * r / n;
  const double bw = o.bin_width > 0 ? o.bin_width : mean_d;
  const double pixel = o.pixel > 0 ? o.pixel : mean_d / 5;

  AngleOfRepose out;
  std::vector<double> rho(n);
  for (std::size_t i = 0; i < n; ++i) {
    rho[i] = std::hypot(pile.x[i].x - c.x, pile.x[i].y - c.y);
    out.pile_height = std::max(out.pile_height, pile.x[i].z + pile.radius[i] - c.z);
    out.pile_radius = std::max(out.pile_radius, rho[i] + pile.radius[i]);
  }
  const double H = out.pile_height, lo = o.band_lo * H, hi = o.band_hi * H;

  out.profile = profile_angle(pile, o, rho, out.pile_radius, bw, lo, hi);

  // 2. Centre-of-mass cone: tan(theta) = 2 z_c / mean(rho), volume-weighted.
  {
    double v = 0, zc = 0, rc = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = pile.radius[i] * pile.radius[i] * pile.radius[i];
      v += w;
      zc += w * (pile.x[i].z - c.z);
      rc += w * rho[i];
    }
    out.cone.mean_deg = std::atan(2.0 * (zc / v) / (rc / v)) * kDeg;
    out.cone.samples = 1;
  }

  silhouette_angle(pile, o, pixel, mean_d, lo, hi, out);
  return out;
}

Silhouette render_silhouette(const PileParticles& pile, const Vec3& c, double view_angle, double pixel) {
  Silhouette s;
  s.pixel = pixel;
  double umax = 0, zmax = 0;
  const double cu = std::cos(view_angle), su = std::sin(view_angle);
  for (std::size_t i = 0; i < pile.x.size(); ++i) {
    umax = std::max(umax, std::fabs((pile.x[i].x - c.x) * cu + (pile.x[i].y - c.y) * su) + pile.radius[i]);
    zmax = std::max(zmax, pile.x[i].z - c.z + pile.radius[i]);
  }
  s.u0 = -umax;
  s.z0 = 0.0;
  s.width = static_cast<int>(std::ceil(2 * umax / pixel));
  s.height = static_cast<int>(std::ceil(zmax / pixel));
  s.covered.assign(static_cast<std::size_t>(s.width) * s.height, 0);
  for (std::size_t i = 0; i < pile.x.size(); ++i) {
    const double u = (pile.x[i].x - c.x) * cu + (pile.x[i].y - c.y) * su - s.u0;
    const double z = pile.x[i].z - c.z, r = pile.radius[i];
    for (int row = std::max(0, int((zmax - z - r) / pixel)); row <= std::min(s.height - 1, int((zmax - z + r) / pixel));
         ++row)
      for (int col = std::max(0, int((u - r) / pixel)); col <= std::min(s.width - 1, int((u + r) / pixel)); ++col) {
        const double du = (col + 0.5) * pixel - u, dz = zmax - (row + 0.5) * pixel - z;
        if (du * du + dz * dz < r * r) s.covered[static_cast<std::size_t>(row) * s.width + col] = 1;
      }
  }
  return s;
}

}  // namespace demcal::measure
