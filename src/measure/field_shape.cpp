// SPDX-License-Identifier: GPL-3.0-or-later
#include "measure/field_shape.hpp"

#include <algorithm>
#include <cmath>

namespace demcal::measure {

namespace {
std::function<bool(std::size_t)> settled(const DisplacementGrid& g, double threshold) {
  return [&g, threshold](std::size_t k) { return g.valid[k] && -g.w[k] >= threshold; };
}
}  // namespace

double max_settlement(const DisplacementGrid& g) {
  double m = 0.0;
  for (std::size_t k = 0; k < g.w.size(); ++k)
    if (g.valid[k]) m = std::max(m, -g.w[k]);
  return m;
}

double settled_area(const DisplacementGrid& g, double threshold) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < g.w.size(); ++k) n += g.valid[k] && -g.w[k] >= threshold;
  return static_cast<double>(n) * g.dx * g.dz;
}

double zone_row_width(const DisplacementGrid& g, int j, const std::function<bool(std::size_t)>& in_zone) {
  int lo = -1, hi = -1;
  for (int i = 0; i < g.nx; ++i)
    if (in_zone(g.index(i, j))) {
      if (lo < 0) lo = i;
      hi = i;
    }
  return lo < 0 ? 0.0 : (hi - lo + 1) * g.dx;
}

double row_width(const DisplacementGrid& g, int j, double threshold) {
  return zone_row_width(g, j, settled(g, threshold));
}

int surface_row(const DisplacementGrid& g) {
  for (int j = g.nz - 1; j >= 0; --j) {
    int valid = 0;
    for (int i = 0; i < g.nx; ++i) valid += g.valid[g.index(i, j)] != 0;
    if (2 * valid >= g.nx && valid > 0) return j;
  }
  return -1;
}

int row_nearest(const DisplacementGrid& g, double z) {
  const int j = static_cast<int>(std::lround((z - g.z0) / g.dz));
  return std::clamp(j, 0, std::max(0, g.nz - 1));
}

double widening_slope(const DisplacementGrid& g, double threshold) {
  double n = 0, sz = 0, sw = 0, szz = 0, szw = 0;
  for (int j = 0; j < g.nz; ++j) {
    const double w = row_width(g, j, threshold);
    if (w <= 0) continue;
    const double z = g.z(j);
    n += 1, sz += z, sw += w, szz += z * z, szw += z * w;
  }
  const double d = n * szz - sz * sz;
  return n < 2 || d <= 0 ? NAN : (n * szw - sz * sw) / d;
}

ZoneExtent zone_extent(const DisplacementGrid& g, const std::function<bool(std::size_t)>& in_zone) {
  ZoneExtent e;
  int bottom = -1, top = -1;
  for (int j = 0; j < g.nz; ++j) {
    const double w = zone_row_width(g, j, in_zone);
    if (w <= 0) continue;
    if (bottom < 0) bottom = j;
    top = j;
    e.width = std::max(e.width, w);
  }
  if (bottom >= 0) e.height = (top - bottom + 1) * g.dz;
  return e;
}

std::function<bool(std::size_t)> strain_zone(const StrainField& s, double level) {
  return [&s, level](std::size_t k) { return s.valid[k] && std::fabs(s.volumetric[k]) >= level; };
}

}  // namespace demcal::measure
