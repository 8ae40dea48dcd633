// EPSD2 rolling resistance, LIGGGHTS `rolling_friction epsd2` (contact-model.md section 5.1):
//   omega_rel projected on the tangent plane (no twist), k_r = k_t R*^2 (Iwashita & Oda 1998),
//   M += k_r omega_rel dt, |M| <= mu_r R* |F_n|; no viscous rolling damper (Wensrich & Katterfeld
//   2012). The stored torque is not re-projected when the normal rotates. Torque -M on i, +M on j.
#pragma once
#include <cmath>

#include "contact/geometry.hpp"
#include "contact/material.hpp"

namespace demcal {

// Updates the stored rolling torque and returns it (apply -M to i and +M to j).
inline Vec3 epsd2_rolling(const ContactGeometry& g, const PairLaw& p, double normal_force, double k_t, double dt,
                          Vec3& torque_spring) {
  Vec3 w = g.omega_rel;
  w -= dot(w, g.n) * g.n;
  const double k_r = k_t * g.r_eff * g.r_eff;
  Vec3 m = torque_spring + (k_r * dt) * w;
  const double cap = p.rolling_friction * g.r_eff * std::fabs(normal_force);
  const double m2 = norm2(m);
  if (m2 > cap * cap) m *= cap / std::sqrt(m2);
  torque_spring = m;
  return m;
}

}  // namespace demcal
