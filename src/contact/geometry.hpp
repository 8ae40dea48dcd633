// SPDX-License-Identifier: GPL-3.0-or-later
// Kinematics of one contact, shared by particle-particle and particle-wall contacts.
// Conventions (contact-model.md section 1): n points from partner j (or the wall) to particle i;
// overlap > 0 in contact; v_n < 0 on approach; lever arms c = R - overlap/2 (walls too).
#pragma once
#include "core/vec3.hpp"

namespace demcal {

struct ContactGeometry {
  Vec3 n;          // unit normal, j -> i
  double overlap;  // delta, m
  double r_eff;    // R*
  double m_eff;    // m*
  double v_n;      // (v_i - v_j) . n
  Vec3 v_tr;       // tangential relative velocity of the contact points
  Vec3 omega_rel;  // relative rotation rate used by the rolling law (not yet projected)
};

// 1/r, R* = R_i R_j / (R_i + R_j) and m* = m_i m_j / (m_i + m_j) with two divisions instead of
// three. R* and m* do not depend on r, so their division overlaps the square root of r^2 and the
// Hertz chain (R* delta -> a -> sqrt(a m*)) is not held up by 1/r.
struct PairScales {
  double inv_r, r_eff, m_eff;
};
inline PairScales pair_scales(double r, double ri, double rj, double mi, double mj) {
  const double rs = ri + rj, ms = mi + mj;
  const double inv = 1.0 / (rs * ms);
  return {1.0 / r, ri * rj * ms * inv, mi * mj * rs * inv};
}

// Pair of spheres: arms c_i = R_i - delta/2, c_j = R_j - delta/2; omega_rel = w_i - w_j.
inline ContactGeometry pair_geometry(const Vec3& n, double overlap, double r_eff, double m_eff, double ri, double rj,
                                     const Vec3& vi, const Vec3& vj, const Vec3& wi, const Vec3& wj) {
  ContactGeometry g;
  g.n = n;
  g.overlap = overlap;
  g.r_eff = r_eff;
  g.m_eff = m_eff;
  const Vec3 vr = vi - vj;
  g.v_n = dot(vr, n);
  const double ci = ri - 0.5 * overlap, cj = rj - 0.5 * overlap;
  g.v_tr = vr - g.v_n * n + cross(n, ci * wi + cj * wj);
  g.omega_rel = wi - wj;
  return g;
}

// Sphere against a wall moving with velocity vw (no wall spin): R* = R, m* = m, arm c = R - delta/2,
// omega_rel = w c / (R - delta) (LIGGGHTS rolling_model_epsd2 wall branch).
inline ContactGeometry wall_geometry(const Vec3& n, double overlap, double r, double m, const Vec3& v, const Vec3& w,
                                     const Vec3& vw) {
  ContactGeometry g;
  g.n = n;
  g.overlap = overlap;
  g.r_eff = r;
  g.m_eff = m;
  const Vec3 vr = v - vw;
  g.v_n = dot(vr, n);
  const double c = r - 0.5 * overlap;
  g.v_tr = vr - g.v_n * n + cross(n, c * w);
  g.omega_rel = (c / (r - overlap)) * w;
  return g;
}

// Lever arm of the tangential force on particle i for torque purposes.
inline double lever_arm(double radius, double overlap) { return radius - 0.5 * overlap; }

}  // namespace demcal
