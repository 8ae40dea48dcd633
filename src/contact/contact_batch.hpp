// The particle-particle contact law of contact_law.hpp (Hertz normal -> Mindlin tangential ->
// EPSD2 rolling) evaluated for a block of contacts at once, in structure-of-arrays form, so that
// the compiler runs it in SIMD lanes (`omp simd`; AVX-512, AVX2 or SSE, whatever the target has).
// The branches of the laws (sliding or sticking, rolling torque capped or not) become per-lane
// selects. The arithmetic is the same as pair_scales -> pair_geometry -> hertz_mindlin_epsd2, step
// for step; tests/contact/batch.test.cpp checks every output against them on random contacts.
// Inputs are the raw pair state; the kernel forms n, the overlap, R*, m* and the kinematics itself.
#pragma once
#include <cmath>

#include "contact/material.hpp"

namespace demcal {

struct alignas(64) ContactBatch {
  static constexpr int kSize = 64;
  // in: x_i - x_j (periodic image applied), radii, masses, v_i - v_j, spins, the law's parameters
  double dx[kSize], dy[kSize], dz[kSize];
  double ri[kSize], rj[kSize], mi[kSize], mj[kSize];
  double vx[kSize], vy[kSize], vz[kSize];
  double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
  double e_star[kSize], g_star[kSize], mu[kSize], mu_r[kSize], damp_n[kSize], damp_t[kSize];
  // in and out: the history (tangential spring, EPSD2 torque), zero for a contact that is new
  double sx[kSize], sy[kSize], sz[kSize], mx[kSize], my[kSize], mz[kSize];
  // out: force on i (minus on j), torques on i and on j, normal force, overlap / min(R_i, R_j)
  double fx[kSize], fy[kSize], fz[kSize];
  double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];
  double fn[kSize], overlap_ratio[kSize];

  void set_law(int c, const PairLaw& p) {
    e_star[c] = p.e_star, g_star[c] = p.g_star, mu[c] = p.friction, mu_r[c] = p.rolling_friction;
    damp_n[c] = p.damping_n, damp_t[c] = p.damping_t;
  }
};

// Evaluates contacts [0, n) of the block (n <= kSize); dt is the time step.
inline void hertz_mindlin_epsd2_batch(ContactBatch& b, int n, double dt) {
#pragma omp simd
  for (int c = 0; c < n; ++c) {
    // pair_scales, pair_geometry
    const double dx = b.dx[c], dy = b.dy[c], dz = b.dz[c];
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double ri = b.ri[c], rj = b.rj[c], mi = b.mi[c], mj = b.mj[c];
    const double rs = ri + rj, ms = mi + mj;
    const double inv = 1.0 / (rs * ms), inv_r = 1.0 / r;
    const double r_eff = ri * rj * ms * inv, m_eff = mi * mj * rs * inv;
    const double nx = inv_r * dx, ny = inv_r * dy, nz = inv_r * dz;
    const double overlap = rs - r;
    const double vx = b.vx[c], vy = b.vy[c], vz = b.vz[c];
    const double v_n = vx * nx + vy * ny + vz * nz;
    const double ci = ri - 0.5 * overlap, cj = rj - 0.5 * overlap;  // lever arms
    const double Wx = ci * b.wix[c] + cj * b.wjx[c], Wy = ci * b.wiy[c] + cj * b.wjy[c],
                 Wz = ci * b.wiz[c] + cj * b.wjz[c];
    const double tx = vx - v_n * nx + (ny * Wz - nz * Wy), ty = vy - v_n * ny + (nz * Wx - nx * Wz),
                 tz = vz - v_n * nz + (nx * Wy - ny * Wx);
    // hertz_normal
    const double a = std::sqrt(r_eff * overlap);
    const double sqrt_am = std::sqrt(a * m_eff);
    const double k_n = (4.0 / 3.0) * b.e_star[c] * a;
    const double f_n = k_n * overlap - (b.damp_n[c] * sqrt_am) * v_n;
    // mindlin_tangential
    const double k_t = 8.0 * b.g_star[c] * a;
    double xx = b.sx[c] + dt * tx, xy = b.sy[c] + dt * ty, xz = b.sz[c] + dt * tz;
    const double xn = xx * nx + xy * ny + xz * nz;
    xx -= xn * nx, xy -= xn * ny, xz -= xn * nz;
    const double limit = b.mu[c] * std::fabs(f_n);
    const double fe2 = k_t * k_t * (xx * xx + xy * xy + xz * xz);
    const bool sliding = fe2 > limit * limit;
    const double scale = limit / std::sqrt(fe2);  // used only where sliding
    const double ks = -k_t * scale, gt = b.damp_t[c] * sqrt_am;
    const double ftx = sliding ? ks * xx : -k_t * xx - gt * tx;
    const double fty = sliding ? ks * xy : -k_t * xy - gt * ty;
    const double ftz = sliding ? ks * xz : -k_t * xz - gt * tz;
    const double keep = sliding ? scale : 1.0;
    b.sx[c] = sliding ? xx * keep : xx, b.sy[c] = sliding ? xy * keep : xy, b.sz[c] = sliding ? xz * keep : xz;
    // epsd2_rolling
    double ox = b.wix[c] - b.wjx[c], oy = b.wiy[c] - b.wjy[c], oz = b.wiz[c] - b.wjz[c];
    const double on = ox * nx + oy * ny + oz * nz;
    ox -= on * nx, oy -= on * ny, oz -= on * nz;
    const double krdt = k_t * r_eff * r_eff * dt;
    double Mx = b.mx[c] + krdt * ox, My = b.my[c] + krdt * oy, Mz = b.mz[c] + krdt * oz;
    const double cap = b.mu_r[c] * r_eff * std::fabs(f_n);
    const double m2 = Mx * Mx + My * My + Mz * Mz;
    const bool capped = m2 > cap * cap;
    const double cut = cap / std::sqrt(m2);  // used only where capped
    Mx = capped ? Mx * cut : Mx, My = capped ? My * cut : My, Mz = capped ? Mz * cut : Mz;
    b.mx[c] = Mx, b.my[c] = My, b.mz[c] = Mz;
    // the forces and torques (n x F_t with lever arms; -M on i, +M on j)
    const double qx = ny * ftz - nz * fty, qy = nz * ftx - nx * ftz, qz = nx * fty - ny * ftx;
    b.fx[c] = f_n * nx + ftx, b.fy[c] = f_n * ny + fty, b.fz[c] = f_n * nz + ftz;
    b.tix[c] = -(ci * qx + Mx), b.tiy[c] = -(ci * qy + My), b.tiz[c] = -(ci * qz + Mz);
    b.tjx[c] = Mx - cj * qx, b.tjy[c] = My - cj * qy, b.tjz[c] = Mz - cj * qz;
    b.fn[c] = f_n;
    b.overlap_ratio[c] = overlap / (ri < rj ? ri : rj);
  }
}

}  // namespace demcal
