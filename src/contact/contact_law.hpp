// SPDX-License-Identifier: GPL-3.0-or-later
// The contact laws the core can use, each composed of sub-models (DESIGN example 3) and written
// once, in the per-contact number form of lane.hpp, so that the per-contact path below and the
// SIMD block path (contact_batch.hpp) run the same arithmetic:
//   HertzMindlinEpsd2: Hertz normal -> Mindlin tangential -> EPSD2 rolling (LIGGGHTS `model hertz
//     tangential history rolling_friction epsd2`, evaluated in that order as LIGGGHTS does)
//   HertzMindlinCdt:   Hertz normal -> Mindlin tangential -> CDT rolling (`rolling_friction cdt`)
//   HookeHistory:      linear normal spring-dashpot -> linear tangential spring with history
//     (LAMMPS `pair_style gran/hooke/history`), no rolling resistance
// A law is a pure function of the geometry, the pair parameters and the contact's history; no
// globals, no I/O. contact/registry.cpp names them for configs.
#pragma once
#include "contact/cdt_rolling.hpp"
#include "contact/epsd2_rolling.hpp"
#include "contact/geometry.hpp"
#include "contact/hertz_normal.hpp"
#include "contact/hooke_normal.hpp"
#include "contact/lane.hpp"
#include "contact/linear_tangential.hpp"
#include "contact/material.hpp"
#include "contact/mindlin_tangential.hpp"

namespace demcal {

// History carried by one contact between steps.
struct ContactHistory {
  Vec3 spring;          // tangential spring xi, m
  Vec3 rolling_torque;  // EPSD2 stored torque M, N m
};

struct ContactResult {
  Vec3 force_i;     // total force on i (minus on j)
  Vec3 tangential;  // F_t on i, for the torques -c (n x F_t)
  Vec3 rolling;     // M: -M on i, +M on j
  double normal_force;
};

struct HertzMindlinEpsd2 {
  static void evaluate(const LaneGeometry& g, const LaneParams& p, double dt, LaneHistory& h, LaneForces& f) {
    const NormalForce nf = hertz_normal_lane(g.overlap, g.r_eff, g.m_eff, g.v_n, p);
    f.f_n = nf.force;
    const double k_t = mindlin_tangential_lane(g, p, nf, dt, h, f);
    epsd2_rolling_lane(g, p, nf.force, k_t, dt, h, f);
  }
  static NormalForce normal(const LaneGeometry& g, const LaneParams& p) {
    return hertz_normal_lane(g.overlap, g.r_eff, g.m_eff, g.v_n, p);
  }
};

struct HertzMindlinCdt {
  static void evaluate(const LaneGeometry& g, const LaneParams& p, double dt, LaneHistory& h, LaneForces& f) {
    const NormalForce nf = hertz_normal_lane(g.overlap, g.r_eff, g.m_eff, g.v_n, p);
    f.f_n = nf.force;
    mindlin_tangential_lane(g, p, nf, dt, h, f);
    cdt_rolling_lane(g, p, nf.elastic, h, f);
  }
  static NormalForce normal(const LaneGeometry& g, const LaneParams& p) { return HertzMindlinEpsd2::normal(g, p); }
};

struct HookeHistory {
  static void evaluate(const LaneGeometry& g, const LaneParams& p, double dt, LaneHistory& h, LaneForces& f) {
    const NormalForce nf = hooke_normal_lane(g.overlap, g.m_eff, g.v_n, p);
    f.f_n = nf.force;
    linear_tangential_lane(g, p, nf, dt, h, f);
    f.mx = f.my = f.mz = 0.0;
    h.mx = h.my = h.mz = 0.0;
  }
  static NormalForce normal(const LaneGeometry& g, const LaneParams& p) {
    return hooke_normal_lane(g.overlap, g.m_eff, g.v_n, p);
  }
};

inline LaneGeometry lane_geometry(const ContactGeometry& g) {
  return {g.n.x,    g.n.y,    g.n.z,    g.overlap,     g.r_eff,       g.m_eff,      g.v_n,
          g.v_tr.x, g.v_tr.y, g.v_tr.z, g.omega_rel.x, g.omega_rel.y, g.omega_rel.z};
}

// One contact through law `Law` (the per-contact path: wall contacts, tests, tools).
template <class Law>
ContactResult evaluate_contact(const ContactGeometry& g, const PairLaw& p, double dt, ContactHistory& h) {
  const LaneGeometry lg = lane_geometry(g);
  LaneHistory lh{h.spring.x, h.spring.y, h.spring.z, h.rolling_torque.x, h.rolling_torque.y, h.rolling_torque.z};
  LaneForces f{};
  Law::evaluate(lg, lane_params(p), dt, lh, f);
  h = {{lh.sx, lh.sy, lh.sz}, {lh.mx, lh.my, lh.mz}};
  const Vec3 ft{f.ftx, f.fty, f.ftz};
  return {f.f_n * g.n + ft, ft, {f.mx, f.my, f.mz}, f.f_n};
}

// The normal force alone (contact statistics and force networks).
template <class Law>
double contact_normal_force(const ContactGeometry& g, const PairLaw& p) {
  return Law::normal(lane_geometry(g), lane_params(p)).force;
}

inline ContactResult hertz_mindlin_epsd2(const ContactGeometry& g, const PairLaw& p, double dt, ContactHistory& h) {
  return evaluate_contact<HertzMindlinEpsd2>(g, p, dt, h);
}

}  // namespace demcal
