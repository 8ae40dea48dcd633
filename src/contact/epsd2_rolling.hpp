// SPDX-License-Identifier: GPL-3.0-or-later
// EPSD2 rolling resistance, LIGGGHTS `rolling_friction epsd2` (contact-model.md section 5.1):
//   omega_rel projected on the tangent plane (no twist), k_r = k_t R*^2 (Iwashita & Oda 1998),
//   M += k_r omega_rel dt, |M| <= mu_r R* |F_n|; no viscous rolling damper (Wensrich & Katterfeld
//   2012). The stored torque is not re-projected when the normal rotates. Torque -M on i, +M on j.
#pragma once
#include <cmath>

#include "contact/geometry.hpp"
#include "contact/lane.hpp"
#include "contact/material.hpp"

namespace demcal {

inline void epsd2_rolling_lane(const LaneGeometry& g, const LaneParams& p, double normal_force, double k_t, double dt,
                               LaneHistory& h, LaneForces& f) {
  const double on = g.wx * g.nx + g.wy * g.ny + g.wz * g.nz;
  const double ox = g.wx - on * g.nx, oy = g.wy - on * g.ny, oz = g.wz - on * g.nz;
  const double krdt = k_t * g.r_eff * g.r_eff * dt;
  const double Mx = h.mx + krdt * ox, My = h.my + krdt * oy, Mz = h.mz + krdt * oz;
  const double cap = p.rolling_friction * g.r_eff * std::fabs(normal_force);
  const double m2 = Mx * Mx + My * My + Mz * Mz;
  const double cut = select(m2 > cap * cap, cap / std::sqrt(m2), 1.0);
  h.mx = f.mx = Mx * cut, h.my = f.my = My * cut, h.mz = f.mz = Mz * cut;
}

// Updates the stored rolling torque and returns it (apply -M to i and +M to j).
inline Vec3 epsd2_rolling(const ContactGeometry& g, const PairLaw& p, double normal_force, double k_t, double dt,
                          Vec3& torque_spring) {
  const LaneGeometry lg{g.n.x,    g.n.y,    g.n.z,    g.overlap,     g.r_eff,       g.m_eff,      g.v_n,
                        g.v_tr.x, g.v_tr.y, g.v_tr.z, g.omega_rel.x, g.omega_rel.y, g.omega_rel.z};
  LaneHistory h{0, 0, 0, torque_spring.x, torque_spring.y, torque_spring.z};
  LaneForces f{};
  epsd2_rolling_lane(lg, lane_params(p), normal_force, k_t, dt, h, f);
  torque_spring = {h.mx, h.my, h.mz};
  return {f.mx, f.my, f.mz};
}

}  // namespace demcal
