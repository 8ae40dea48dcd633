// SPDX-License-Identifier: GPL-3.0-or-later
#include "piv/scale.hpp"

#include <cmath>

#include "core/error.hpp"

namespace demcal::piv {

ImageScale scale_from_points(Point2 a, Point2 b, double distance_m, Point2 origin) {
  const double px = std::hypot(b.x - a.x, b.y - a.y);
  if (!(px > 0) || !(distance_m > 0)) throw InputError("PIV scale: the two points must differ and the distance be > 0");
  return {distance_m / px, origin.x, origin.y};
}

measure::DisplacementGrid to_displacement_grid(const PivField& grid, const FrameResult& frame, const ImageScale& s) {
  if (grid.subsets.empty() || frame.points.size() != grid.subsets.size())
    throw InputError("PIV: the frame does not belong to this grid");
  const double step = grid.step, gx0 = grid.x_first, gy0 = grid.y_first;
  const double ybottom = gy0 + (grid.ny - 1) * step;
  measure::DisplacementGrid g =
      measure::make_displacement_grid((gx0 - s.origin_x) * s.m_per_px, (s.origin_y - ybottom) * s.m_per_px,
                                      step * s.m_per_px, step * s.m_per_px, grid.nx, grid.ny);
  for (std::size_t n = 0; n < grid.node.size(); ++n) {
    if (grid.node[n] < 0) continue;
    const int i = static_cast<int>(n % grid.nx), jimg = static_cast<int>(n / grid.nx);
    const std::size_t k = g.index(i, grid.ny - 1 - jimg);  // image rows run down, z rows up
    const TrackedPoint& p = frame.points[grid.node[n]];
    g.valid[k] = p.valid();
    g.u[k] = p.u * s.m_per_px;
    g.w[k] = -p.v * s.m_per_px;
  }
  g.source = "demcal PIV";
  return g;
}

}  // namespace demcal::piv
