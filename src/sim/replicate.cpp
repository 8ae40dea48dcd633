// SPDX-License-Identifier: GPL-3.0-or-later
// See replicate.hpp.
#include "sim/replicate.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace demcal {

Simulation replicate_periodic(const Simulation& sim, int n) {
  if (n < 1) throw InputError("replicate: " + std::to_string(n) + " copies; at least 1 expected");
  World w = sim.world();
  int a = -1;
  for (int k = 0; k < 3; ++k)
    if (w.domain.periodic[k]) {
      if (a >= 0) throw InputError("replicate: the state has more than one periodic axis");
      a = k;
    }
  if (a < 0) throw InputError("replicate: the state has no periodic axis");
  const double L = w.domain.length(a), grow = (n - 1) * L;
  Vec3 e{};
  e[a] = 1.0;
  for (Wall& wl : w.walls) {
    const Vec3 v_axis = cross(wl.normal, wl.axis_u);
    if (wl.kind == WallKind::Plane && std::abs(wl.normal[a]) > 0.0)
      throw InputError("replicate: wall '" + wl.name + "' is not parallel to the periodic axis");
    if (wl.kind == WallKind::Cylinder) throw InputError("replicate: wall '" + wl.name + "' is a cylinder");
    if (wl.kind != WallKind::Plate) continue;
    const bool along_u = std::abs(wl.axis_u[a]) == 1.0;
    if (!along_u && std::abs(v_axis[a]) != 1.0)
      throw InputError("replicate: plate '" + wl.name + "' is not aligned with the periodic axis");
    double& half = along_u ? wl.half_u : wl.half_v;
    double& hole_half = along_u ? wl.hole_half_u : wl.hole_half_v;
    if (wl.point[a] - half > w.domain.lo[a] || wl.point[a] + half < w.domain.hi[a])
      throw InputError("replicate: plate '" + wl.name + "' does not span the period");
    if (wl.has_hole && hole_half < half)
      throw InputError("replicate: the hole of plate '" + wl.name + "' does not span the plate along the period");
    half += 0.5 * grow;
    if (wl.has_hole) hole_half = half;  // still spanning the plate
    wl.point = wl.point + (0.5 * grow) * e;
  }
  for (SinkRegion& sk : w.sinks)
    if (sk.lo[a] <= w.domain.lo[a] && sk.hi[a] >= w.domain.hi[a]) sk.hi[a] += grow;
  w.domain.hi[a] += grow;
  Particles& P = w.particles;
  std::vector<ParticleSpec> copies;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const double shift = L * std::floor((P.x[i][a] - w.domain.lo[a]) / L);
    P.x[i] = P.x[i] - shift * e;
    P.x_origin[i] = P.x_origin[i] - shift * e;
    for (int k = 1; k < n; ++k)
      copies.push_back({P.x[i] + (k * L) * e, P.radius[i], P.material[i], P.v[i], P.omega[i]});
  }
  w.pairs.clear();
  for (auto& h : w.wall_history) h.assign(P.size(), ContactHistory{});
  for (auto& t : w.wall_touching) t.assign(P.size(), 0);
  w.x_ref.clear();
  w.forces_valid = false;
  Simulation out(std::move(w));
  out.add_particles(copies);
  // The copies sit after the originals in slot order, so each force chunk would reach across the
  // whole array: the first rebuild sorts the slots spatially.
  out.sort_at_next_rebuild();
  return out;
}

}  // namespace demcal
