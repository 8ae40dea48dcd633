// SPDX-License-Identifier: GPL-3.0-or-later
// Constant directional torque (CDT) rolling resistance, LIGGGHTS `rolling_friction cdt`, EDEM's
// rolling friction "type A" (Ai et al. 2011, model A): a torque of constant size against the
// relative rotation,
//   M = mu_r R* F_n,el  w / |w|,  then its component along n removed (no twisting torque),
// with F_n,el = k_n delta the elastic normal force and w = omega_i - omega_j (the whole relative
// rotation, as LIGGGHTS takes it). No history; M = 0 where w = 0. Torque -M on i, +M on j.
// Known limitation of the model (Ai et al. 2011): the torque flips sign with w, so a sphere at
// rest rocks by one time step's rotation instead of holding a static torque.
#pragma once
#include <cmath>

#include "contact/lane.hpp"
#include "contact/material.hpp"

namespace demcal {

inline void cdt_rolling_lane(const LaneGeometry& g, const LaneParams& p, double elastic_normal_force, LaneHistory& h,
                             LaneForces& f) {
  const double w2 = g.wx * g.wx + g.wy * g.wy + g.wz * g.wz;
  const double s = select(w2 > 0.0, p.rolling_friction * g.r_eff * elastic_normal_force / std::sqrt(w2), 0.0);
  double Mx = s * g.wx, My = s * g.wy, Mz = s * g.wz;
  const double mn = Mx * g.nx + My * g.ny + Mz * g.nz;
  Mx -= mn * g.nx, My -= mn * g.ny, Mz -= mn * g.nz;
  f.mx = Mx, f.my = My, f.mz = Mz;
  h.mx = h.my = h.mz = 0.0;  // nothing stored
}

}  // namespace demcal
