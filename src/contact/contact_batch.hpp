// SPDX-License-Identifier: GPL-3.0-or-later
// A contact law of contact_law.hpp evaluated for a block of particle-particle contacts at once, in
// structure-of-arrays form, so that the compiler runs it in SIMD lanes (AVX-512, AVX2 or SSE,
// whatever the target has). The loop is marked `GCC ivdep` (the lanes are independent) and left to
// GCC's auto-vectoriser, which runs after inlining; `omp simd` would not do: GCC turns the law's
// by-reference locals into per-lane arrays before inlining and then vectorises nothing (measured:
// 13x slower). Each lane forms its contact's geometry (n, the overlap, R*,
// m*, the kinematics: pair_scales -> pair_geometry, step for step) and calls the same law the
// per-contact path calls; the laws are branch-free, so their branches (sliding or sticking, a
// rolling torque capped or not) become per-lane selects. tests/contact/batch.test.cpp checks every
// output of every registered law against the per-contact path on random contacts.
#pragma once
#include <cmath>

#include "contact/contact_law.hpp"
#include "contact/material.hpp"

namespace demcal {

// What both blocks below hand a law per lane: its parameters (a PairLaw's) and the contact's
// history (tangential spring, EPSD2 torque; in and out, zero for a contact that is new). Read into
// the law's LaneParams / LaneHistory member by member: an aggregate copy in the vectorised loop
// keeps GCC from vectorising it.
struct alignas(64) LawLanes {
  static constexpr int kSize = 64;
  double e_star[kSize], g_star[kSize], friction[kSize], rolling_friction[kSize], damp_n[kSize], damp_t[kSize];
  double k_n[kSize], k_t[kSize], damp_hooke[kSize];
  double sx[kSize], sy[kSize], sz[kSize], mx[kSize], my[kSize], mz[kSize];

  void set_law(int c, const PairLaw& p) {
    e_star[c] = p.e_star, g_star[c] = p.g_star, friction[c] = p.friction, rolling_friction[c] = p.rolling_friction;
    damp_n[c] = p.damping_n, damp_t[c] = p.damping_t;
    k_n[c] = p.k_n, k_t[c] = p.k_t, damp_hooke[c] = p.damping_hooke;
  }
  [[gnu::always_inline]] void load(int c, LaneParams& p, LaneHistory& h) const {
    p.e_star = e_star[c], p.g_star = g_star[c], p.friction = friction[c], p.rolling_friction = rolling_friction[c];
    p.damping_n = damp_n[c], p.damping_t = damp_t[c];
    p.k_n = k_n[c], p.k_t = k_t[c], p.damping_hooke = damp_hooke[c];
    h.sx = sx[c], h.sy = sy[c], h.sz = sz[c], h.mx = mx[c], h.my = my[c], h.mz = mz[c];
  }
  [[gnu::always_inline]] void store_history(int c, const LaneHistory& h) {
    sx[c] = h.sx, sy[c] = h.sy, sz[c] = h.sz, mx[c] = h.mx, my[c] = h.my, mz[c] = h.mz;
  }
};

struct alignas(64) ContactBatch : LawLanes {
  // in: x_i - x_j (periodic image applied), radii, masses, v_i - v_j, spins (and LawLanes')
  double dx[kSize], dy[kSize], dz[kSize];
  double ri[kSize], rj[kSize], mi[kSize], mj[kSize];
  double vx[kSize], vy[kSize], vz[kSize];
  double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
  // out: force on i (minus on j), torques on i and on j, normal force, overlap
  double fx[kSize], fy[kSize], fz[kSize];
  double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];
  double fn[kSize];
  // The overlap in single precision, for the force pass to screen for the overlap limit. Its 32-bit
  // lanes also make the vectoriser take two registers of contacts per iteration, two independent
  // chains of square roots and divisions where one would wait on its own latency (one iteration of
  // the law is longer than the core's window): the block runs 16-17 % faster in every clone
  // (results/bench/law_lanes.md). Keep a 32-bit output in this loop.
  float overlap_f[kSize];
  // Whether lane c's overlap / min(R_i, R_j) may exceed `limit`: the float overlap against the
  // limit a millionth lower, a margin well past the float's rounding (6e-8), so that no contact
  // past the limit escapes; the exact test is overlap_ratio(c) > limit.
  bool near_limit(int c, double limit) const {
    return overlap_f[c] > limit * (1.0 - 1e-6) * (ri[c] < rj[c] ? ri[c] : rj[c]);
  }
  // overlap / min(R_i, R_j) of lane c, formed again as the lanes form it, for the rare contact
  // near_limit flags (in the lanes it was a division per contact, one in ten)
  double overlap_ratio(int c) const {
    const double r = std::sqrt(dx[c] * dx[c] + dy[c] * dy[c] + dz[c] * dz[c]);
    return ((ri[c] + rj[c]) - r) / (ri[c] < rj[c] ? ri[c] : rj[c]);
  }
};

// Evaluates contacts [0, n) of the block (n <= kSize) through law `Law`; dt is the time step.
// Always inlined, so that a dispatched caller (contact/registry.cpp) compiles it for its own
// instruction set.
template <class Law>
[[gnu::always_inline]] inline void evaluate_batch(ContactBatch& b, int n, double dt) {
#pragma GCC ivdep
  for (int c = 0; c < n; ++c) {
    // pair_scales, pair_geometry
    const double dx = b.dx[c], dy = b.dy[c], dz = b.dz[c];
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double ri = b.ri[c], rj = b.rj[c], mi = b.mi[c], mj = b.mj[c];
    const double rs = ri + rj, ms = mi + mj;
    const double inv = 1.0 / (rs * ms), inv_r = 1.0 / r;
    LaneGeometry g;
    g.r_eff = ri * rj * ms * inv, g.m_eff = mi * mj * rs * inv;
    g.nx = inv_r * dx, g.ny = inv_r * dy, g.nz = inv_r * dz;
    g.overlap = rs - r;
    const double vx = b.vx[c], vy = b.vy[c], vz = b.vz[c];
    g.v_n = vx * g.nx + vy * g.ny + vz * g.nz;
    const double ci = ri - 0.5 * g.overlap, cj = rj - 0.5 * g.overlap;  // lever arms
    const double Wx = ci * b.wix[c] + cj * b.wjx[c], Wy = ci * b.wiy[c] + cj * b.wjy[c],
                 Wz = ci * b.wiz[c] + cj * b.wjz[c];
    g.tx = vx - g.v_n * g.nx + (g.ny * Wz - g.nz * Wy);
    g.ty = vy - g.v_n * g.ny + (g.nz * Wx - g.nx * Wz);
    g.tz = vz - g.v_n * g.nz + (g.nx * Wy - g.ny * Wx);
    g.wx = b.wix[c] - b.wjx[c], g.wy = b.wiy[c] - b.wjy[c], g.wz = b.wiz[c] - b.wjz[c];
    LaneParams p;
    LaneHistory h;
    b.load(c, p, h);
    LaneForces f;
    Law::evaluate(g, p, dt, h, f);
    b.store_history(c, h);
    // the forces and torques (n x F_t with lever arms; -M on i, +M on j)
    const double qx = g.ny * f.ftz - g.nz * f.fty, qy = g.nz * f.ftx - g.nx * f.ftz, qz = g.nx * f.fty - g.ny * f.ftx;
    b.fx[c] = f.f_n * g.nx + f.ftx, b.fy[c] = f.f_n * g.ny + f.fty, b.fz[c] = f.f_n * g.nz + f.ftz;
    b.tix[c] = -(ci * qx + f.mx), b.tiy[c] = -(ci * qy + f.my), b.tiz[c] = -(ci * qz + f.mz);
    b.tjx[c] = f.mx - cj * qx, b.tjy[c] = f.my - cj * qy, b.tjz[c] = f.mz - cj * qz;
    b.fn[c] = f.f_n;
    b.overlap_f[c] = static_cast<float>(g.overlap);
  }
}

// A block of contacts whose geometry is already formed (the wall contacts: contact/geometry.hpp's
// wall_geometry), for the law alone: the per-contact path's lane_geometry and lane_params in
// structure-of-arrays form, so that the law runs in SIMD lanes (tests/contact/batch.test.cpp checks
// the bits equal to that path's). The force pass (sim/force_kernels.cpp) forms the geometry and what
// is made of the law's forces in lanes too, operation for operation as wall_geometry and result do
// (tests/sim/force_kernels.test.cpp checks the pass against the per-contact path).
struct alignas(64) LawBatch : LawLanes {
  // in: LaneGeometry (and LawLanes')
  double nx[kSize], ny[kSize], nz[kSize], overlap[kSize], r_eff[kSize], m_eff[kSize], v_n[kSize];
  double tx[kSize], ty[kSize], tz[kSize], wx[kSize], wy[kSize], wz[kSize];
  // out: LaneForces (normal force, tangential force on i, rolling torque M: -M on i)
  double f_n[kSize], ftx[kSize], fty[kSize], ftz[kSize], rx[kSize], ry[kSize], rz[kSize];
  // out of the force pass's wall block (sim/force_kernels.cpp), formed from the above in lanes: the
  // force on i and the torque taken from i
  double fx[kSize], fy[kSize], fz[kSize], qx[kSize], qy[kSize], qz[kSize];

  void set(int c, const ContactGeometry& g, const PairLaw& p, const ContactHistory& h) {
    set_state(c, g, h);
    set_law(c, p);
  }
  // The geometry and history of lane c, its law left as it was (a caller with one law for every
  // lane sets it once).
  void set_state(int c, const ContactGeometry& g, const ContactHistory& h) {
    const LaneGeometry l = lane_geometry(g);
    nx[c] = l.nx, ny[c] = l.ny, nz[c] = l.nz, overlap[c] = l.overlap, r_eff[c] = l.r_eff, m_eff[c] = l.m_eff;
    v_n[c] = l.v_n, tx[c] = l.tx, ty[c] = l.ty, tz[c] = l.tz, wx[c] = l.wx, wy[c] = l.wy, wz[c] = l.wz;
    sx[c] = h.spring.x, sy[c] = h.spring.y, sz[c] = h.spring.z;
    mx[c] = h.rolling_torque.x, my[c] = h.rolling_torque.y, mz[c] = h.rolling_torque.z;
  }
  ContactHistory history(int c) const { return {{sx[c], sy[c], sz[c]}, {mx[c], my[c], mz[c]}}; }
  // What evaluate_contact returns for lane c, n its contact normal.
  ContactResult result(int c, const Vec3& n) const {
    const Vec3 ft{ftx[c], fty[c], ftz[c]};
    return {f_n[c] * n + ft, ft, {rx[c], ry[c], rz[c]}, f_n[c]};
  }
};

// Evaluates lanes [0, n) of a LawBatch (n <= kSize) through law `Law`. Always inlined, as
// evaluate_batch.
template <class Law>
[[gnu::always_inline]] inline void evaluate_law_batch(LawBatch& b, int n, double dt) {
#pragma GCC ivdep
  for (int c = 0; c < n; ++c) {
    LaneGeometry g;
    g.nx = b.nx[c], g.ny = b.ny[c], g.nz = b.nz[c], g.overlap = b.overlap[c], g.r_eff = b.r_eff[c];
    g.m_eff = b.m_eff[c], g.v_n = b.v_n[c], g.tx = b.tx[c], g.ty = b.ty[c], g.tz = b.tz[c];
    g.wx = b.wx[c], g.wy = b.wy[c], g.wz = b.wz[c];
    LaneParams p;
    LaneHistory h;
    b.load(c, p, h);
    LaneForces f;
    f.f_n = 0, f.ftx = 0, f.fty = 0, f.ftz = 0, f.mx = 0, f.my = 0, f.mz = 0;  // as evaluate_contact's f{}
    Law::evaluate(g, p, dt, h, f);
    b.store_history(c, h);
    b.f_n[c] = f.f_n, b.ftx[c] = f.ftx, b.fty[c] = f.fty, b.ftz[c] = f.ftz, b.rx[c] = f.mx, b.ry[c] = f.my,
    b.rz[c] = f.mz;
  }
}

inline void hertz_mindlin_epsd2_batch(ContactBatch& b, int n, double dt) {
  evaluate_batch<HertzMindlinEpsd2>(b, n, dt);
}

}  // namespace demcal
