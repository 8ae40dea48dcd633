// The composed contact law used by the core: Hertz normal -> Mindlin tangential -> EPSD2 rolling,
// evaluated in that order as LIGGGHTS does (contact_models.h). A pure function of the geometry,
// the pair parameters and the contact's history; no globals, no I/O.
#pragma once
#include "contact/epsd2_rolling.hpp"
#include "contact/geometry.hpp"
#include "contact/hertz_normal.hpp"
#include "contact/material.hpp"
#include "contact/mindlin_tangential.hpp"

namespace demcal {

// History carried by one contact between steps.
struct ContactHistory {
  Vec3 spring;          // tangential spring xi, m
  Vec3 rolling_torque;  // EPSD2 stored torque M, N m
};

struct ContactResult {
  Vec3 force_i;   // total force on i (minus on j)
  Vec3 tangential;  // F_t on i, for the torques -c (n x F_t)
  Vec3 rolling;     // M: -M on i, +M on j
  double normal_force;
};

inline ContactResult hertz_mindlin_epsd2(const ContactGeometry& g, const PairLaw& p, double dt, ContactHistory& h) {
  const NormalForce nf = hertz_normal(g, p);
  const TangentialForce tf = mindlin_tangential(g, p, nf, dt, h.spring);
  const Vec3 m = epsd2_rolling(g, p, nf.force, tf.stiffness, dt, h.rolling_torque);
  return {nf.force * g.n + tf.force, tf.force, m, nf.force};
}

}  // namespace demcal
