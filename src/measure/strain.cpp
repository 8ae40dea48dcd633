// SPDX-License-Identifier: GPL-3.0-or-later
#include "measure/strain.hpp"

#include <cmath>

namespace demcal::measure {

namespace {

// d f / d(axis) at node (i, j); false when no valid neighbour along the axis.
bool derivative(const DisplacementGrid& g, const std::vector<double>& f, int i, int j, bool along_x, double& out) {
  const int di = along_x ? 1 : 0, dj = along_x ? 0 : 1;
  const double h = along_x ? g.dx : g.dz;
  auto ok = [&](int a, int b) { return a >= 0 && b >= 0 && a < g.nx && b < g.nz && g.valid[g.index(a, b)]; };
  const bool fwd = ok(i + di, j + dj), back = ok(i - di, j - dj);
  if (fwd && back)
    out = (f[g.index(i + di, j + dj)] - f[g.index(i - di, j - dj)]) / (2 * h);
  else if (fwd)
    out = (f[g.index(i + di, j + dj)] - f[g.index(i, j)]) / h;
  else if (back)
    out = (f[g.index(i, j)] - f[g.index(i - di, j - dj)]) / h;
  else
    return false;
  return true;
}

}  // namespace

StrainField strain_field(const DisplacementGrid& g) {
  StrainField s;
  s.nx = g.nx, s.nz = g.nz;
  const std::size_t n = static_cast<std::size_t>(g.nx) * g.nz;
  s.exx.assign(n, 0), s.ezz.assign(n, 0), s.exz.assign(n, 0), s.volumetric.assign(n, 0), s.max_shear.assign(n, 0);
  s.valid.assign(n, 0);
  for (int j = 0; j < g.nz; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = g.index(i, j);
      if (!g.valid[k]) continue;
      double dudx, dudz, dwdx, dwdz;
      if (!derivative(g, g.u, i, j, true, dudx) || !derivative(g, g.w, i, j, true, dwdx) ||
          !derivative(g, g.u, i, j, false, dudz) || !derivative(g, g.w, i, j, false, dwdz))
        continue;
      s.exx[k] = dudx, s.ezz[k] = dwdz, s.exz[k] = 0.5 * (dudz + dwdx);
      s.volumetric[k] = dudx + dwdz;
      s.max_shear[k] = std::sqrt((dudx - dwdz) * (dudx - dwdz) + 4 * s.exz[k] * s.exz[k]);
      s.valid[k] = 1;
    }
  return s;
}

}  // namespace demcal::measure
