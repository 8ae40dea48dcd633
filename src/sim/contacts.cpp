// SPDX-License-Identifier: GPL-3.0-or-later
#include "sim/contacts.hpp"

#include <cmath>

#include "contact/geometry.hpp"
#include "contact/hertz_normal.hpp"
#include "contact/registry.hpp"

namespace demcal {

std::vector<ContactRecord> collect_contacts(const World& w) {
  std::vector<ContactRecord> out;
  const Particles& P = w.particles;
  const auto& L = w.pairs;
  const int nm = w.material_count();
  if (L.offset.size() != P.size() + 1) return out;  // no neighbour list yet
  const ContactModel& model = find_contact_model(w.contact_model);
  for (std::size_t i = 0; i < P.size(); ++i)
    for (int k = L.offset[i]; k < L.offset[i + 1]; ++k) {
      const int j = L.partner[k];
      Vec3 d = P.x[i] - P.x[j];
      if (!L.shift.empty()) d += L.shift[k];
      const double r = norm(d), overlap = P.radius[i] + P.radius[j] - r;
      if (overlap <= 0.0) continue;
      const PairScales sc = pair_scales(r, P.radius[i], P.radius[j], P.mass[i], P.mass[j]);
      const Vec3 n = sc.inv_r * d;
      const ContactGeometry g = pair_geometry(n, overlap, sc.r_eff, sc.m_eff, P.radius[i], P.radius[j], P.v[i], P.v[j],
                                              P.omega[i], P.omega[j]);
      const double fn = model.normal_force(g, w.pair_law[P.material[i] * nm + P.material[j]]);
      out.push_back({P.id[i], P.id[j], fn, overlap, P.x[i] - (P.radius[i] - 0.5 * overlap) * n, n});
    }
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const Wall& wall = w.walls[k];
    if (!wall.active(w.time)) continue;
    const Vec3 off = wall.motion.displacement(w.time);
    const Vec3 vw = wall.motion.velocity_at(w.time);
    for (int i : w.wall_candidates[k]) {
      if (static_cast<std::size_t>(i) >= P.size()) continue;
      const WallTouch t = wall_touch(wall, off, wall.hole_open(w.time), P.x[i], P.radius[i]);
      if (t.overlap <= 0.0) continue;
      const ContactGeometry g = wall_geometry(t.n, t.overlap, P.radius[i], P.mass[i], P.v[i], P.omega[i], vw);
      const double fn = model.normal_force(g, w.pair_law[P.material[i] * nm + wall.material]);
      out.push_back({P.id[i], -1 - static_cast<std::int64_t>(k), fn, t.overlap,
                     P.x[i] - (P.radius[i] - 0.5 * t.overlap) * t.n, t.n});
    }
  }
  return out;
}

}  // namespace demcal
