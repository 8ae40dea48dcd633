// SPDX-License-Identifier: GPL-3.0-or-later
// The state of one contact as plain numbers, the form every contact law is written in once: the
// per-contact path (contact_law.hpp) fills it from Vec3s, the SIMD block path (contact_batch.hpp)
// fills one per lane of an `omp simd` loop, and both call the same law. A law is branch-free
// (`select`, not `if`), so that in the block path each lane takes its own side of every branch.
#pragma once
#include <cmath>

namespace demcal {

// Conventions as in geometry.hpp: n from the partner (or wall) to particle i, overlap > 0 in
// contact, v_n < 0 on approach; v_t the tangential velocity of the contact points; w the relative
// rotation rate the rolling laws use (not yet projected).
struct LaneGeometry {
  double nx, ny, nz;
  double overlap, r_eff, m_eff, v_n;
  double tx, ty, tz;
  double wx, wy, wz;
};

// The history a contact carries between steps: tangential spring and stored rolling torque.
struct LaneHistory {
  double sx, sy, sz;
  double mx, my, mz;
};

// What a law gives back: the normal force (with damping), the tangential force on i and the
// rolling torque M (-M on i, +M on j).
struct LaneForces {
  double f_n;
  double ftx, fty, ftz;
  double mx, my, mz;
};

// The pair parameters a law reads (PairLaw's numbers, contact/material.hpp). A trivial type with
// no default member values: GCC vectorises a loop that fills one per lane member by member, not
// one that copies a default-initialised aggregate.
struct LaneParams {
  double e_star, g_star, friction, rolling_friction, damping_n, damping_t;
  double k_n, k_t, damping_hooke;
};

inline double select(bool c, double a, double b) { return c ? a : b; }

}  // namespace demcal
