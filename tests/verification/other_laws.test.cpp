// SPDX-License-Identifier: GPL-3.0-or-later
// The two further contact laws of the registry against closed-form results (contact-model.md,
// "Other laws"), as the paper's law is verified in collisions / rest_roll_slide:
//   hertz_mindlin_cdt: a sphere rolling on a plane decelerates at a = (5/7) mu_r g (the CDT torque
//     mu_r R F_n opposes the rotation at full size from the start: no elastic build-up) and stops
//     at t = v0 / a; a sliding start ends in rolling at 5/7 v0 less the rolling loss.
//   hooke_history: a free binary collision returns exactly the restitution e and lasts
//     t_c = pi / sqrt(k_n / m* - gamma^2), gamma = c_n / (2 m*); a sphere resting on a plane sinks
//     by m g / k_n; a sliding sphere starts rolling at 5/7 v0 at t = 2 v0 / (7 mu g).
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "support/report.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {

constexpr double R = 1.2e-3, g = 9.81, kn = 1e4;

// make_sim with the law named and, for hooke_history, the springs given.
Simulation make_law_sim(const std::string& model, double e, double mu, double mu_r, double dt, Vec3 gravity,
                        double half = 0.2) {
  Simulation s = make_sim({e, mu, mu_r}, dt, gravity, half);
  s.set_contact_model(model);  // checks the interaction given by make_sim
  return s;
}

Simulation hooke_sim(double e, double mu, double dt, Vec3 gravity) {
  Simulation s;
  Domain d;
  d.lo = {-0.2, -0.2, -0.2};
  d.hi = {0.2, 0.2, 0.2};
  s.set_domain(d);
  Settings st;
  st.dt = dt;
  st.gravity = gravity;
  st.threads = 1;
  s.set_settings(st);
  s.set_contact_model("hooke_history");
  s.add_material({"sand", kE, kNu, kRho});
  Interaction in{.restitution = e, .friction = mu, .rolling_friction = 0.0};
  in.normal_stiffness = kn;
  s.set_interaction(MaterialId{0}, MaterialId{0}, in);
  return s;
}

}  // namespace

TEST(HertzMindlinCdt, RollingSphereDeceleratesAtFiveSeventhsMuRGAndStops) {
  const double v0 = 0.5, mu_r = 0.3, ds = 8.4849e-8, c = R - ds / 2;
  Simulation s = make_law_sim("hertz_mindlin_cdt", 0.2, 0.4, mu_r, 1e-6, {0, 0, -g});
  s.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, 0));
  s.add_particles({{{0, 0, R - ds}, R, 0, {v0, 0, 0}, {0, v0 / c, 0}}});
  const auto& P = s.world().particles;
  s.run_for(0.01);
  const double v1 = P.v[0].x, t1 = s.world().time;
  s.run_for(0.1);
  const double decel = (v1 - P.v[0].x) / (s.world().time - t1);
  // the torque acts on the contact: R* = R, F_n,el = m g at rest on the plane
  report("CDT rolling sphere: deceleration 5/7 mu_r g (m/s^2)", decel, 5.0 / 7.0 * mu_r * g, 2e-3);
  EXPECT_NEAR(decel / (5.0 / 7.0 * mu_r * g), 1.0, 2e-3);
  double t_stop = -1;
  while (s.world().time < 0.4 && t_stop < 0) {
    s.step();
    if (P.v[0].x <= 0.0) t_stop = s.world().time;
  }
  const double expected = v0 / (5.0 / 7.0 * mu_r * g);
  report("CDT rolling sphere: stopping time v0 / (5/7 mu_r g) (s)", t_stop, expected, 0.01);
  EXPECT_NEAR(t_stop / expected, 1.0, 0.01);
}

TEST(HertzMindlinCdt, TorqueHasNoTwistAndVanishesWithoutRotation) {
  const Material m{"sand", kE, kNu, kRho};
  const PairLaw law = make_pair_law(m, m, {0.2, 0.4, 0.3, true});
  const double r = 1e-3, mass = 1e-5, overlap = 1e-5;
  const PairScales sc = pair_scales(2 * r - overlap, r, r, mass, mass);
  ContactHistory h{};
  // spin about n only (twist): no torque; about a tangent: mu_r R* F_el against it
  ContactGeometry twist = pair_geometry({0, 0, 1}, overlap, sc.r_eff, sc.m_eff, r, r, {}, {}, {0, 0, 5}, {});
  EXPECT_EQ(norm(evaluate_contact<HertzMindlinCdt>(twist, law, 1e-6, h).rolling), 0.0);
  ContactGeometry still = pair_geometry({0, 0, 1}, overlap, sc.r_eff, sc.m_eff, r, r, {}, {}, {}, {});
  EXPECT_EQ(norm(evaluate_contact<HertzMindlinCdt>(still, law, 1e-6, h).rolling), 0.0);
  ContactGeometry roll = pair_geometry({0, 0, 1}, overlap, sc.r_eff, sc.m_eff, r, r, {}, {}, {0, 2, 1}, {});
  const ContactResult c = evaluate_contact<HertzMindlinCdt>(roll, law, 1e-6, h);
  const double f_el = 4.0 / 3.0 * law.e_star * std::sqrt(sc.r_eff * overlap) * overlap;
  EXPECT_NEAR(c.rolling.y, 0.3 * sc.r_eff * f_el * 2 / std::sqrt(5.0), 1e-12 * f_el * r);
  EXPECT_NEAR(c.rolling.z, 0.0, 1e-20);
  EXPECT_EQ(norm(h.rolling_torque), 0.0);  // nothing stored
}

TEST(HookeHistory, FreeCollisionReturnsTheRestitutionAndLastsTheAnalyticTime) {
  const double m = sphere_mass(R), m_eff = 0.5 * m;
  for (double e : {0.3, 0.7, 1.0}) {
    const double beta = restitution_beta(e), w0 = std::sqrt(kn / m_eff);
    const double t_c = M_PI / (w0 * std::sqrt(1 - beta * beta));
    const double dt = t_c / 2000;
    Simulation s = hooke_sim(e, 0.4, dt, {0, 0, 0});
    s.add_particles({{{-(R + 1e-7), 0, 0}, R, 0, {0.5, 0, 0}}, {{R + 1e-7, 0, 0}, R, 0, {-0.5, 0, 0}}});
    bool touched = false;
    long steps = 0;
    for (int k = 0; k < 1000000; ++k) {
      s.step();
      const auto& x = s.world().particles.x;
      if (2 * R - (x[1].x - x[0].x) > 0)
        touched = true, ++steps;
      else if (touched)
        break;
    }
    const auto& v = s.world().particles.v;
    const double e_out = v[1].x - v[0].x;
    report("hooke_history head-on restitution, e=" + std::to_string(e).substr(0, 3), e_out, e, 2e-3);
    report("hooke_history head-on contact duration (s), e=" + std::to_string(e).substr(0, 3), steps * dt, t_c, 2e-3);
    EXPECT_NEAR(e_out / e, 1.0, 2e-3) << "e = " << e;
    EXPECT_NEAR(steps * dt / t_c, 1.0, 2e-3) << "e = " << e;
  }
}

TEST(HookeHistory, SphereOnAPlaneSinksByMgOverKn) {
  Simulation s = hooke_sim(0.2, 0.4, 2e-7, {0, 0, -g});
  s.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, 0));
  s.add_particles({{{0, 0, R}, R, 0}});
  s.run_for(0.02);
  const double expected = sphere_mass(R) * g / kn;
  const double overlap = R - s.world().particles.x[0].z;
  report("hooke_history sphere on a plane: static overlap m g / k_n (m)", overlap, expected, 1e-6);
  EXPECT_NEAR(overlap / expected, 1.0, 1e-6);
}

TEST(HookeHistory, SlidingSphereStartsRollingAtFiveSeventhsOfV0) {
  const double v0 = 0.5, mu = 0.4, ds = sphere_mass(R) * g / kn;
  Simulation s = hooke_sim(0.2, mu, 2e-7, {0, 0, -g});
  s.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, 0));
  s.add_particles({{{0, 0, R - ds}, R, 0, {v0, 0, 0}}});
  const auto& P = s.world().particles;
  double t_roll = -1;
  while (s.world().time < 0.2) {
    s.step();
    const double slip = P.v[0].x - P.omega[0].y * (R - ds / 2);
    if (std::fabs(slip) < 1e-3 * v0) {
      t_roll = s.world().time;
      break;
    }
  }
  const double expected_t = 2 * v0 / (7 * mu * g);
  ASSERT_GT(t_roll, 0);
  report("hooke_history sliding sphere: time to pure rolling 2 v0/(7 mu g) (s)", t_roll, expected_t, 0.01);
  EXPECT_NEAR(t_roll / expected_t, 1.0, 0.01);
  s.run_for(0.02);
  report("hooke_history sliding sphere: rolling speed 5/7 v0 (m/s)", P.v[0].x, 5.0 / 7.0 * v0, 0.01);
  EXPECT_NEAR(P.v[0].x / (5.0 / 7.0 * v0), 1.0, 0.01);
}

TEST(ContactRegistry, LawsRefuseTheParametersTheyDoNotUse) {
  Simulation s;
  s.add_material({"sand", kE, kNu, kRho});
  s.set_contact_model("hooke_history");
  EXPECT_THROW(
      s.set_interaction(MaterialId{0}, MaterialId{0}, {.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.0}),
      InputError);  // no normal_stiffness
  Interaction with_roll{.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.3};
  with_roll.normal_stiffness = kn;
  EXPECT_THROW(s.set_interaction(MaterialId{0}, MaterialId{0}, with_roll),
               InputError);  // no rolling resistance in this law
  Simulation t;
  t.add_material({"sand", kE, kNu, kRho});
  Interaction springs{.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.3};
  springs.normal_stiffness = kn;
  EXPECT_THROW(t.set_interaction(MaterialId{0}, MaterialId{0}, springs),
               InputError);  // springs belong to hooke_history
  EXPECT_THROW(t.set_contact_model("hooke"), InputError);
}
