// SPDX-License-Identifier: GPL-3.0-or-later
#include "measure/void_ratio.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace demcal::measure {

double sphere_volume_in_box(const Vec3& c, double r, const Box3& b, int n) {
  const double full = 4.0 / 3.0 * M_PI * r * r * r;
  if (c.x - r >= b.lo.x && c.x + r <= b.hi.x && c.y - r >= b.lo.y && c.y + r <= b.hi.y && c.z - r >= b.lo.z &&
      c.z + r <= b.hi.z)
    return full;
  if (c.x + r <= b.lo.x || c.x - r >= b.hi.x || c.y + r <= b.lo.y || c.y - r >= b.hi.y || c.z + r <= b.lo.z ||
      c.z - r >= b.hi.z)
    return 0.0;
  // midpoint rule over the part of the sphere's x-y footprint inside the box's x-y rectangle
  const double x0 = std::max(b.lo.x, c.x - r), x1 = std::min(b.hi.x, c.x + r);
  const double y0 = std::max(b.lo.y, c.y - r), y1 = std::min(b.hi.y, c.y + r);
  const double hx = (x1 - x0) / n, hy = (y1 - y0) / n;
  double v = 0;
  for (int j = 0; j < n; ++j) {
    const double y = y0 + (j + 0.5) * hy, dy = y - c.y;
    for (int i = 0; i < n; ++i) {
      const double x = x0 + (i + 0.5) * hx, dx = x - c.x, rho2 = dx * dx + dy * dy;
      if (rho2 >= r * r) continue;
      const double h = std::sqrt(r * r - rho2);
      const double len = std::min(b.hi.z, c.z + h) - std::max(b.lo.z, c.z - h);
      if (len > 0) v += len;
    }
  }
  return v * hx * hy;
}

VoidRatio void_ratio(const std::vector<Vec3>& x, const std::vector<double>& radius, const Box3& region, int cut_grid) {
  if (x.size() != radius.size()) throw InputError("void ratio: positions and radii differ in length");
  if (!(region.hi.x > region.lo.x && region.hi.y > region.lo.y && region.hi.z > region.lo.z))
    throw InputError("void ratio: the measurement region is empty");
  if (cut_grid < 4) throw InputError("void ratio: cut_grid must be >= 4");
  VoidRatio out;
  out.region_volume = region.volume();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double v = sphere_volume_in_box(x[i], radius[i], region, cut_grid);
    if (v <= 0) continue;
    const double full = 4.0 / 3.0 * M_PI * radius[i] * radius[i] * radius[i];
    (v == full ? out.whole : out.cut)++;
    out.solid_volume += v;
  }
  if (!(out.solid_volume > 0)) throw InputError("void ratio: no solid in the measurement region");
  out.void_ratio = (out.region_volume - out.solid_volume) / out.solid_volume;
  out.porosity = out.void_ratio / (1 + out.void_ratio);
  return out;
}

}  // namespace demcal::measure
