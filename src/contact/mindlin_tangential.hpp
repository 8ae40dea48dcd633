// Mindlin no-slip tangential spring with total-displacement history, Coulomb limit on the
// elastic part, spring truncated on sliding; LIGGGHTS `tangential history`
// (contact-model.md section 4):
//   xi += v_tr dt; xi -= (xi.n) n;  F_e = -k_t xi,  k_t = 8 G* a
//   sliding  (k_t|xi| > mu|F_n|): F_t = F_e mu|F_n|/(k_t|xi|), xi = -F_t/k_t  (no damping)
//   sticking:                     F_t = F_e - gamma_t v_tr,   gamma_t = -2 sqrt(5/6) beta sqrt(k_t m*)
#pragma once
#include <cmath>

#include "contact/geometry.hpp"
#include "contact/hertz_normal.hpp"
#include "contact/material.hpp"

namespace demcal {

struct TangentialForce {
  Vec3 force;        // F_t on particle i
  double stiffness;  // k_t, also the base of the EPSD2 rolling stiffness
};

inline TangentialForce mindlin_tangential(const ContactGeometry& g, const PairLaw& p, const NormalForce& nf,
                                          double dt, Vec3& spring) {
  const double k_t = 8.0 * p.g_star * nf.contact_radius;
  Vec3 xi = spring + dt * g.v_tr;
  xi -= dot(xi, g.n) * g.n;
  const double limit = p.friction * std::fabs(nf.force);
  const double fe2 = k_t * k_t * norm2(xi);
  Vec3 ft;
  if (fe2 > limit * limit) {
    // Sliding: keep the spring's direction, cut its length to mu|F_n|/k_t.
    const double scale = limit / std::sqrt(fe2);
    ft = (-k_t * scale) * xi;
    xi *= scale;
  } else {
    ft = -k_t * xi - (p.damping_t * nf.sqrt_am) * g.v_tr;
  }
  spring = xi;
  return {ft, k_t};
}

}  // namespace demcal
