// SPDX-License-Identifier: GPL-3.0-or-later
#include "measure/displacement_grid.hpp"

#include <cmath>

#include "core/error.hpp"

namespace demcal::measure {

DisplacementGrid make_displacement_grid(double x0, double z0, double dx, double dz, int nx, int nz) {
  if (nx < 1 || nz < 1 || !(dx > 0) || !(dz > 0))
    throw InputError("displacement grid: needs nx, nz >= 1 and spacings > 0");
  DisplacementGrid g;
  g.nx = nx, g.nz = nz, g.x0 = x0, g.z0 = z0, g.dx = dx, g.dz = dz;
  const std::size_t n = static_cast<std::size_t>(nx) * nz;
  g.u.assign(n, 0.0), g.w.assign(n, 0.0), g.valid.assign(n, 0);
  return g;
}

void gather_particle_displacements(DisplacementGrid& g, const std::vector<Vec3>& x_ref, const std::vector<Vec3>& x_now,
                                   const std::vector<char>& include, double window, int min_particles) {
  if (x_ref.size() != x_now.size() || (!include.empty() && include.size() != x_ref.size()))
    throw InputError("gather displacements: position arrays differ in length");
  if (!(window > 0)) throw InputError("gather displacements: window must be > 0");
  const std::size_t n = static_cast<std::size_t>(g.nx) * g.nz;
  std::vector<double> su(n, 0), sw(n, 0);
  std::vector<int> count(n, 0);
  const double h = 0.5 * window;
  for (std::size_t p = 0; p < x_ref.size(); ++p) {
    if (!include.empty() && !include[p]) continue;
    const Vec3& r = x_ref[p];
    const int i0 = std::max(0, static_cast<int>(std::ceil((r.x - h - g.x0) / g.dx)));
    const int i1 = std::min(g.nx - 1, static_cast<int>(std::floor((r.x + h - g.x0) / g.dx)));
    const int j0 = std::max(0, static_cast<int>(std::ceil((r.z - h - g.z0) / g.dz)));
    const int j1 = std::min(g.nz - 1, static_cast<int>(std::floor((r.z + h - g.z0) / g.dz)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const std::size_t k = g.index(i, j);
        su[k] += x_now[p].x - r.x, sw[k] += x_now[p].z - r.z, ++count[k];
      }
  }
  for (std::size_t k = 0; k < n; ++k) {
    g.valid[k] = count[k] >= min_particles;
    g.u[k] = g.valid[k] ? su[k] / count[k] : 0.0;
    g.w[k] = g.valid[k] ? sw[k] / count[k] : 0.0;
  }
}

double normalised_rms_difference(const DisplacementGrid& a, const DisplacementGrid& b, int* nodes) {
  if (a.nx != b.nx || a.nz != b.nz) throw InputError("field difference: the grids differ in size");
  double s = 0, mx = 0;
  int n = 0;
  for (std::size_t k = 0; k < a.u.size(); ++k) {
    if (!a.valid[k] || !b.valid[k]) continue;
    s += (a.u[k] - b.u[k]) * (a.u[k] - b.u[k]) + (a.w[k] - b.w[k]) * (a.w[k] - b.w[k]);
    mx = std::max(mx, std::hypot(b.u[k], b.w[k]));
    ++n;
  }
  if (nodes) *nodes = n;
  if (n == 0 || !(mx > 0)) return NAN;
  return std::sqrt(s / n) / mx;
}

}  // namespace demcal::measure
