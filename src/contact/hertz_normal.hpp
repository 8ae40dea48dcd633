// Hertz normal force with restitution-based (Tsuji-type) damping, LIGGGHTS `model hertz`
// (contact-model.md section 3):
//   a = sqrt(R* delta), k_n = 4/3 E* a, S_n = 2 E* a,
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  F_n = k_n delta - gamma_n v_n.
// No clamp: F_n turns slightly attractive at the end of a damped contact, as in LIGGGHTS with
// limitForce off; the exact restitution mapping (Antypov & Elliott 2011) holds only unclamped.
#pragma once
#include <cmath>

#include "contact/geometry.hpp"
#include "contact/material.hpp"

namespace demcal {

struct NormalForce {
  double force;           // F_n, positive = repulsive, includes damping
  double contact_radius;  // a = sqrt(R* delta)
  double sqrt_am;         // sqrt(a m*), shared with the tangential damping
};

inline NormalForce hertz_normal(const ContactGeometry& g, const PairLaw& p) {
  const double a = std::sqrt(g.r_eff * g.overlap);
  const double sqrt_am = std::sqrt(a * g.m_eff);
  const double k_n = (4.0 / 3.0) * p.e_star * a;
  const double gamma_n = p.damping_n * sqrt_am;
  return {k_n * g.overlap - gamma_n * g.v_n, a, sqrt_am};
}

}  // namespace demcal
