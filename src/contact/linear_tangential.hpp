// SPDX-License-Identifier: GPL-3.0-or-later
// Linear tangential spring with history, LAMMPS `gran/hooke/history`: xi += v_tr dt, projected on
// the tangent plane each step; F_t = -k_t xi - c_t v_tr with the Coulomb limit mu |F_n| on the
// whole force (spring and dashpot); where it slides, F_t is cut to the limit and the spring set
// to what gives that force: xi = -(F_t + c_t v_tr) / k_t (LAMMPS rescales the same way). c_t is
// half the normal dashpot (LAMMPS's default gamma_t = gamma_n / 2).
#pragma once
#include <cmath>

#include "contact/hertz_normal.hpp"
#include "contact/lane.hpp"
#include "contact/material.hpp"

namespace demcal {

// Returns k_t.
inline double linear_tangential_lane(const LaneGeometry& g, const LaneParams& p, const NormalForce& nf, double dt,
                                     LaneHistory& h, LaneForces& f) {
  const double k_t = p.k_t, c_t = 0.5 * p.damping_hooke * nf.sqrt_am;
  double xx = h.sx + dt * g.tx, xy = h.sy + dt * g.ty, xz = h.sz + dt * g.tz;
  const double xn = xx * g.nx + xy * g.ny + xz * g.nz;
  xx -= xn * g.nx, xy -= xn * g.ny, xz -= xn * g.nz;
  const double fx = -k_t * xx - c_t * g.tx, fy = -k_t * xy - c_t * g.ty, fz = -k_t * xz - c_t * g.tz;
  const double limit = p.friction * std::fabs(nf.force);
  const double f2 = fx * fx + fy * fy + fz * fz;
  const bool sliding = f2 > limit * limit;
  const double scale = select(sliding, limit / std::sqrt(f2), 1.0);
  f.ftx = scale * fx, f.fty = scale * fy, f.ftz = scale * fz;
  const double inv_k = 1.0 / k_t;
  h.sx = select(sliding, -(f.ftx + c_t * g.tx) * inv_k, xx);
  h.sy = select(sliding, -(f.fty + c_t * g.ty) * inv_k, xy);
  h.sz = select(sliding, -(f.ftz + c_t * g.tz) * inv_k, xz);
  return k_t;
}

}  // namespace demcal
