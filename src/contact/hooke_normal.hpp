// SPDX-License-Identifier: GPL-3.0-or-later
// Linear spring-dashpot normal force, LAMMPS `pair_style gran/hooke/history` (Silbert et al. 2001,
// Brilliantov et al. 1996 as LAMMPS writes it): F_n = k_n delta - c_n v_n, with the dashpot set
// from the restitution e for each contact's m*: c_n = -2 beta sqrt(k_n m*), beta = ln e /
// sqrt(ln^2 e + pi^2) (material.hpp). Then e is exact for a free binary collision and the contact
// lasts t_c = pi / sqrt(k_n / m* - (c_n / 2 m*)^2) (contact-model.md, linear spring-dashpot).
// LAMMPS gives gamma_n per unit mass instead (c_n = m* gamma_n): the same law with e depending on
// m*; here e is the input, as in LIGGGHTS `model hooke`. No clamp, as in the Hertz law.
#pragma once
#include <cmath>

#include "contact/hertz_normal.hpp"
#include "contact/material.hpp"

namespace demcal {

inline NormalForce hooke_normal_lane(double overlap, double m_eff, double v_n, const LaneParams& p) {
  const double sqrt_km = std::sqrt(p.k_n * m_eff);  // c_n = damping_hooke sqrt(k_n m*)
  const double elastic = p.k_n * overlap;
  return {elastic - (p.damping_hooke * sqrt_km) * v_n, elastic, 0.0, sqrt_km};
}

inline NormalForce hooke_normal(const ContactGeometry& g, const PairLaw& p) {
  return hooke_normal_lane(g.overlap, g.m_eff, g.v_n, lane_params(p));
}

}  // namespace demcal
