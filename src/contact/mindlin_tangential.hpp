// SPDX-License-Identifier: GPL-3.0-or-later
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
#include "contact/lane.hpp"
#include "contact/material.hpp"

namespace demcal {

struct TangentialForce {
  Vec3 force;        // F_t on particle i
  double stiffness;  // k_t, also the base of the EPSD2 rolling stiffness
};

// The spring of a contact with stiffness k_t and sticking damping c_t under the Coulomb limit
// mu |F_n| on its elastic part (LIGGGHTS): updates the spring in h, writes F_t to f.
inline void coulomb_spring_lane(const LaneGeometry& g, double k_t, double c_t, double mu, double f_n, double dt,
                                LaneHistory& h, LaneForces& f) {
  double xx = h.sx + dt * g.tx, xy = h.sy + dt * g.ty, xz = h.sz + dt * g.tz;
  const double xn = xx * g.nx + xy * g.ny + xz * g.nz;
  xx -= xn * g.nx, xy -= xn * g.ny, xz -= xn * g.nz;
  const double limit = mu * std::fabs(f_n);
  const double fe2 = k_t * k_t * (xx * xx + xy * xy + xz * xz);
  const bool sliding = fe2 > limit * limit;
  const double scale = limit / std::sqrt(fe2);  // used only where sliding
  const double ks = -k_t * scale;
  f.ftx = select(sliding, ks * xx, -k_t * xx - c_t * g.tx);
  f.fty = select(sliding, ks * xy, -k_t * xy - c_t * g.ty);
  f.ftz = select(sliding, ks * xz, -k_t * xz - c_t * g.tz);
  const double keep = select(sliding, scale, 1.0);
  h.sx = xx * keep, h.sy = xy * keep, h.sz = xz * keep;
}

// Mindlin: k_t = 8 G* a, c_t = damping_t sqrt(a m*); returns k_t.
inline double mindlin_tangential_lane(const LaneGeometry& g, const LaneParams& p, const NormalForce& nf, double dt,
                                      LaneHistory& h, LaneForces& f) {
  const double k_t = 8.0 * p.g_star * nf.contact_radius;
  coulomb_spring_lane(g, k_t, p.damping_t * nf.sqrt_am, p.friction, nf.force, dt, h, f);
  return k_t;
}

inline TangentialForce mindlin_tangential(const ContactGeometry& g, const PairLaw& p, const NormalForce& nf, double dt,
                                          Vec3& spring) {
  const LaneGeometry lg{g.n.x,    g.n.y,    g.n.z,    g.overlap,     g.r_eff,       g.m_eff,      g.v_n,
                        g.v_tr.x, g.v_tr.y, g.v_tr.z, g.omega_rel.x, g.omega_rel.y, g.omega_rel.z};
  LaneHistory h{spring.x, spring.y, spring.z, 0, 0, 0};
  LaneForces f{};
  const double k_t = mindlin_tangential_lane(lg, lane_params(p), nf, dt, h, f);
  spring = {h.sx, h.sy, h.sz};
  return {{f.ftx, f.fty, f.ftz}, k_t};
}

}  // namespace demcal
