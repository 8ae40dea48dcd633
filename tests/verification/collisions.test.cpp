// SPDX-License-Identifier: GPL-3.0-or-later
// Head-on particle-particle and particle-wall collisions (contact-model.md section 8.1):
// Hertz contact duration, realised restitution, exact agreement with the LIGGGHTS 3.8 algorithm.
#include <gtest/gtest.h>

#include <cmath>

#include "support/report.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {

constexpr double R = 1.2e-3;

// Two equal spheres approaching at v_rel along x, starting 2e-7 m apart.
struct Outcome {
  double restitution;  // (v2 - v1) / v_rel after separation
  double duration;     // time with overlap > 0
  double ke_ratio;
};

Outcome head_on_pair(double e, double dt, double v_rel = 1.0) {
  Simulation s = make_sim({e, 0.4, 0.3}, dt);
  s.add_particles({{{-(R + 1e-7), 0, 0}, R, 0, {0.5 * v_rel, 0, 0}}, {{R + 1e-7, 0, 0}, R, 0, {-0.5 * v_rel, 0, 0}}});
  const double ke0 = s.kinetic_energy();
  bool touched = false;
  long steps_in_contact = 0;
  for (int k = 0; k < 1000000; ++k) {
    s.step();
    const auto& x = s.world().particles.x;
    const double overlap = 2 * R - (x[1].x - x[0].x);
    if (overlap > 0) {
      touched = true;
      ++steps_in_contact;
    } else if (touched)
      break;
  }
  const auto& v = s.world().particles.v;
  return {(v[1].x - v[0].x) / v_rel, steps_in_contact * dt, s.kinetic_energy() / ke0};
}

// Hertz elastic collision time t_c = 2 * 1.4716 * delta_max / v with
// delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) (the often quoted 2.94 prefactor is rounded).
double hertz_time(double m_eff, double e_star, double r_eff, double v) {
  const double delta_max = std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
  return 2.0 * 1.4716 * delta_max / v;
}

double e_star_same() { return 1.0 / (2.0 * (1.0 - kNu * kNu) / kE); }

}  // namespace

TEST(HeadOnCollision, ElasticContactDurationMatchesHertzWithin1Percent) {
  const double m = sphere_mass(R);
  const double expected = hertz_time(0.5 * m, e_star_same(), 0.5 * R, 1.0);
  EXPECT_NEAR(expected, 6.4254e-5, 1e-8);  // the number quoted in contact-model.md
  const Outcome o = head_on_pair(1.0, 1e-7);
  report("pair head-on e=1, v=1 m/s: Hertz contact duration (s), dt=1e-7", o.duration, expected, 0.01);
  EXPECT_NEAR(o.duration / expected, 1.0, 0.01);
  EXPECT_NEAR(o.restitution, 1.0, 1e-5);
}

TEST(HeadOnCollision, RealisedRestitutionMatchesTargetForSeveralE) {
  // Continuous-time restitution is exactly e (Antypov & Elliott 2011); the discrete scheme is
  // first order in dt: at dt = 1e-7 s (0.5 % of the Rayleigh time) the error stays below 0.2 %.
  for (double e : {0.2, 0.5, 0.9}) {
    const Outcome o = head_on_pair(e, 1e-7);
    report("pair head-on restitution, e=" + std::to_string(e).substr(0, 3) + ", dt=1e-7", o.restitution, e, 2e-3);
    EXPECT_NEAR(o.restitution / e, 1.0, 2e-3) << "e = " << e;
  }
}

TEST(HeadOnCollision, ReproducesLiggghtsDiscreteRestitutionExactly) {
  // LIGGGHTS 3.8 [run] = reference re-implementation to 12 digits, contact-model.md 8.1.
  report("pair head-on restitution e=0.2, dt=1e-6, vs LIGGGHTS 3.8", head_on_pair(0.2, 1e-6).restitution,
         0.198312878157, 1e-9);
  report("pair head-on restitution e=0.2, dt=1e-6, vs analytic e (first order in dt; spec: -0.85 %)",
         head_on_pair(0.2, 1e-6).restitution, 0.2, 0.0085);
  EXPECT_NEAR(head_on_pair(0.2, 1e-6).restitution, 0.198312878157, 1e-10);
  EXPECT_NEAR(head_on_pair(0.2, 2e-6).restitution, 0.194614, 1e-6);
  EXPECT_NEAR(head_on_pair(0.2, 2e-7).restitution, 0.199610, 1e-6);
}

TEST(HeadOnCollision, ElasticFrictionlessKineticEnergyReturns) {
  // contact-model.md 8.5: |dKE/KE| < 1e-5 at dt <= 1e-6 s (LIGGGHTS 0.99999410 at 1e-6).
  Outcome o = head_on_pair(1.0, 1e-6);
  report("pair head-on e=1, mu=0: KE after / before, dt=1e-6", o.ke_ratio, 1.0, 1e-5);
  EXPECT_NEAR(o.ke_ratio, 0.99999410, 1e-7);
  EXPECT_LT(std::fabs(o.ke_ratio - 1.0), 1e-5);
}

namespace {

Outcome wall_impact(double e, double dt, double v) {
  Simulation s = make_sim({e, 0.4, 0.3}, dt);
  s.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, 0));
  s.add_particles({{{0, 0, R + 1e-7}, R, 0, {0, 0, -v}}});
  bool touched = false;
  long steps_in_contact = 0;
  for (int k = 0; k < 1000000; ++k) {
    s.step();
    const double overlap = R - s.world().particles.x[0].z;
    if (overlap > 0) {
      touched = true;
      ++steps_in_contact;
    } else if (touched)
      break;
  }
  return {s.world().particles.v[0].z / v, steps_in_contact * dt, 0};
}

}  // namespace

TEST(WallCollision, ElasticContactDurationMatchesHertzWithin1Percent) {
  // Wall of the particle's own type: E* as for a pair, R* = R, m* = m.
  const double expected = hertz_time(sphere_mass(R), e_star_same(), R, 0.5);
  const Outcome o = wall_impact(1.0, 1e-7, 0.5);
  report("wall impact e=1, v=0.5 m/s: Hertz contact duration (s), dt=1e-7", o.duration, expected, 0.01);
  EXPECT_NEAR(o.duration / expected, 1.0, 0.01);
  EXPECT_NEAR(o.restitution, 1.0, 1e-5);
}

TEST(WallCollision, RestitutionMatchesTargetAndLiggghts) {
  for (double e : {0.2, 0.5, 0.9}) {
    const double got = wall_impact(e, 1e-7, 0.5).restitution;
    report("wall impact restitution, e=" + std::to_string(e).substr(0, 3) + ", dt=1e-7", got, e, 2e-3);
    EXPECT_NEAR(got / e, 1.0, 2e-3) << e;
  }
  EXPECT_NEAR(wall_impact(0.2, 1e-6, 0.5).restitution, 0.197971, 1e-6);  // LIGGGHTS [run]
}
