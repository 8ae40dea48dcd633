// SPDX-License-Identifier: GPL-3.0-or-later
// Hertz normal force with restitution-based (Tsuji-type) damping, LIGGGHTS `model hertz`
// (contact-model.md section 3):
//   a = sqrt(R* delta), k_n = 4/3 E* a, S_n = 2 E* a,
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  F_n = k_n delta - gamma_n v_n.
// No clamp: F_n turns slightly attractive at the end of a damped contact, as in LIGGGHTS with
// limitForce off; the exact restitution mapping (Antypov & Elliott 2011) holds only unclamped.
#pragma once
#include <cmath>

#include "contact/geometry.hpp"
#include "contact/lane.hpp"
#include "contact/material.hpp"

namespace demcal {

struct NormalForce {
  double force;           // F_n, positive = repulsive, includes damping
  double elastic;         // k_n delta, the elastic part (the CDT rolling torque scales with it)
  double contact_radius;  // a = sqrt(R* delta)
  double sqrt_am;         // sqrt(a m*), shared with the tangential damping
};

inline NormalForce hertz_normal_lane(double overlap, double r_eff, double m_eff, double v_n, const LaneParams& p) {
  const double a = std::sqrt(r_eff * overlap);
  const double sqrt_am = std::sqrt(a * m_eff);
  const double k_n = (4.0 / 3.0) * p.e_star * a;
  const double elastic = k_n * overlap;
  return {elastic - (p.damping_n * sqrt_am) * v_n, elastic, a, sqrt_am};
}

inline NormalForce hertz_normal(const ContactGeometry& g, const PairLaw& p) {
  return hertz_normal_lane(g.overlap, g.r_eff, g.m_eff, g.v_n, lane_params(p));
}

}  // namespace demcal
