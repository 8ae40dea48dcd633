// SPDX-License-Identifier: GPL-3.0-or-later
// A sphere on a plane under gravity (contact-model.md sections 8.2-8.4): static Hertz overlap,
// sliding to rolling at 5/7 v0, EPSD2 rolling deceleration, incline held or rolling either side of
// the EPSD2 threshold tan(theta) = mu_r.
#include <gtest/gtest.h>

#include <cmath>

#include "support/report.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {

constexpr double R = 1.2e-3, g = 9.81;
constexpr double kDeg = M_PI / 180.0;

// The domain reaches 0.2 m each way: a rolling sphere stops 0.059 m from its start, beyond the
// default 0.05 m (it stayed only because a lone particle leaving the domain was never removed).
Simulation sphere_on_floor(Pair p, double dt, Vec3 gravity, Vec3 v0 = {}, Vec3 w0 = {}, double z0 = R) {
  Simulation s = make_sim(p, dt, gravity, 0.2);
  s.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, 0));
  s.add_particles({{{0, 0, z0}, R, 0, v0, w0}});
  return s;
}

}  // namespace

TEST(SphereOnPlane, StaticOverlapMatchesHertz) {
  // delta_s = (3 m g / (4 E* sqrt R))^(2/3), wall of the particle's type: 8.484873e-8 m.
  Simulation s = sphere_on_floor({}, 1e-6, {0, 0, -g});
  s.run_for(4e-3);
  const double e_star = 1.0 / (2.0 * (1.0 - kNu * kNu) / kE);
  const double expected = std::pow(3.0 * sphere_mass(R) * g / (4.0 * e_star * std::sqrt(R)), 2.0 / 3.0);
  EXPECT_NEAR(expected, 8.484873e-8, 1e-13);
  const double overlap = R - s.world().particles.x[0].z;
  report("sphere resting on a plane: static Hertz overlap (m)", overlap, expected, 5e-3);
  EXPECT_NEAR(overlap / expected, 1.0, 1e-6);  // issue asks 0.5 %; LIGGGHTS agrees to 1e-10
}

TEST(SphereOnPlane, SlidingSphereStartsRollingAtFiveSeventhsOfV0) {
  // mu_r = 0: slip ends at t = 2 v0 / (7 mu g) with v = 5/7 v0.
  const double v0 = 0.5, mu = 0.4;
  Simulation s = sphere_on_floor({0.2, mu, 0.0}, 1e-6, {0, 0, -g}, {v0, 0, 0}, {}, R - 8.4849e-8);
  const auto& P = s.world().particles;
  double t_roll = -1;
  while (s.world().time < 0.2) {
    s.step();
    const double slip = P.v[0].x - P.omega[0].y * (R - 8.4849e-8 / 2);
    if (std::fabs(slip) < 1e-3 * v0) {
      t_roll = s.world().time;
      break;
    }
  }
  const double expected_t = 2 * v0 / (7 * mu * g);
  ASSERT_GT(t_roll, 0);
  EXPECT_NEAR(t_roll / expected_t, 1.0, 0.01);
  report("sliding sphere, mu_r=0: time to pure rolling 2 v0/(7 mu g) (s)", t_roll, expected_t, 0.01);
  s.run_for(0.02);  // then it rolls without losing speed
  report("sliding sphere, mu_r=0: rolling speed 5/7 v0 (m/s)", P.v[0].x, 5.0 / 7.0 * v0, 0.01);
  EXPECT_NEAR(P.v[0].x / (5.0 / 7.0 * v0), 1.0, 0.01);
}

TEST(SphereOnPlane, Epsd2StopsARollingSphereAtTheAnalyticDeceleration) {
  // Pure rolling start: a = -(5/7) mu_r g; LIGGGHTS geometry gives 2.1021747 m/s^2, stop at
  // s = v0^2 / (2 a) = 0.0594622 m after t = 0.2379 s.
  const double v0 = 0.5, mu_r = 0.3, ds = 8.4849e-8;
  const double c = R - ds / 2;
  Simulation s = sphere_on_floor({0.2, 0.4, mu_r}, 1e-6, {0, 0, -g}, {v0, 0, 0}, {0, v0 / c, 0}, R - ds);
  const auto& P = s.world().particles;
  s.run_for(0.01);
  const double v1 = P.v[0].x, t1 = s.world().time;
  s.run_for(0.1);
  const double decel = (v1 - P.v[0].x) / (s.world().time - t1);
  report("EPSD2 rolling sphere: deceleration 5/7 mu_r g (m/s^2)", decel, 5.0 / 7.0 * mu_r * g, 2e-4);
  EXPECT_NEAR(decel / (5.0 / 7.0 * mu_r * g), 1.0, 2e-4);
  EXPECT_NEAR(decel, 2.1021747, 2e-4);
  double t_stop = -1;
  while (s.world().time < 0.3) {
    s.step();
    if (P.v[0].x <= 0.0 && t_stop < 0) t_stop = s.world().time;
  }
  s.run_for(0.05);  // the elastic rock-back dies out
  EXPECT_NEAR(t_stop / 0.2379, 1.0, 0.01);
  report("EPSD2 rolling sphere: stopping time (s)", t_stop, 0.2379, 0.01);
  report("EPSD2 rolling sphere: stopping distance (m), vs LIGGGHTS", P.x[0].x, 0.0594622, 0.005);
  EXPECT_NEAR(P.x[0].x / 0.0594622, 1.0, 0.005);
  EXPECT_LT(std::fabs(P.v[0].x), 1e-4);
}

TEST(SphereOnPlane, Epsd2SlidingStartThenRollingToRest) {
  // omega0 = 0: slip ends at t1 = v0 / (g (3.5 mu - 2.5 mu_r)) = 0.07841 s, rest at 0.16989 s after
  // x = 0.035939 m (analytic; LIGGGHTS 0.035745, -0.5 % from the transition transient). +-1 %.
  const double v0 = 0.5, ds = 8.4849e-8;
  Simulation s = sphere_on_floor({0.2, 0.4, 0.3}, 1e-6, {0, 0, -g}, {v0, 0, 0}, {}, R - ds);
  const auto& P = s.world().particles;
  double t_stop = -1;
  while (s.world().time < 0.25) {
    s.step();
    if (P.v[0].x <= 0.0 && t_stop < 0) t_stop = s.world().time;
  }
  s.run_for(0.05);
  EXPECT_NEAR(t_stop / 0.16989, 1.0, 0.01);
  EXPECT_NEAR(P.x[0].x / 0.035939, 1.0, 0.01);
  report("EPSD2 sliding start: time to rest (s)", t_stop, 0.16989, 0.01);
  report("EPSD2 sliding start: distance to rest (m)", P.x[0].x, 0.035939, 0.01);
}

namespace {

// Acceleration along the slope from v between t = 0.01 and 0.04 s (as in contact-model.md 8.3).
double incline_acceleration(double theta_deg, Pair p = {}) {
  const double th = theta_deg * kDeg;
  const double ds = 8.4849e-8 * std::pow(std::cos(th), 2.0 / 3.0);
  Simulation s = sphere_on_floor(p, 1e-6, {g * std::sin(th), 0, -g * std::cos(th)}, {}, {}, R - ds);
  s.run_for(0.01);
  const double v1 = s.world().particles.v[0].x;
  s.run_for(0.03);
  return (s.world().particles.v[0].x - v1) / 0.03;
}

}  // namespace

TEST(SphereOnIncline, HeldBelowAndRollsAboveTheEpsd2Threshold) {
  // Static while tan(theta) <= mu_r = 0.3 (16.699 deg): after the elastic start-up transient
  // (rolling spring loading, about 15 ms) the sphere is at rest, having crept about a micrometre.
  for (double th : {16.0, 16.5}) {
    const double t = th * kDeg;
    const double ds = 8.4849e-8 * std::pow(std::cos(t), 2.0 / 3.0);
    Simulation s = sphere_on_floor({}, 1e-6, {g * std::sin(t), 0, -g * std::cos(t)}, {}, {}, R - ds);
    s.run_for(0.06);
    EXPECT_LT(std::fabs(s.world().particles.v[0].x), 1e-12) << th;
    EXPECT_LT(std::fabs(s.world().particles.x[0].x), 3e-6) << th;
  }
  // Rolling without slip above: a = 5/7 g (sin - mu_r cos). LIGGGHTS: 17 deg 0.03833, 25 deg 1.05608.
  for (double th : {17.0, 20.0, 25.0, 30.0}) {
    const double t = th * kDeg;
    const double expected = 5.0 / 7.0 * g * (std::sin(t) - 0.3 * std::cos(t));
    const double got = incline_acceleration(th);
    report("incline " + std::to_string(int(th)) + " deg, EPSD2: rolling acceleration (m/s^2)", got, expected,
           th < 18 ? 0.01 : 1e-3);
    EXPECT_NEAR(got / expected, 1.0, th < 18 ? 0.01 : 1e-3) << th << " deg";
  }
  EXPECT_NEAR(incline_acceleration(17.0), 0.03833, 2e-4);
}

TEST(SphereOnIncline, SlidesWithSlipAboveTheNoSlipLimit) {
  // tan(theta) > (7 mu - 5 mu_r)/2 = 0.65 (33.02 deg): a = g (sin - mu cos). LIGGGHTS 40 deg: 3.29979.
  for (double th : {33.5, 40.0}) {
    const double t = th * kDeg;
    const double got = incline_acceleration(th), expected = g * (std::sin(t) - 0.4 * std::cos(t));
    report("incline " + std::to_string(th).substr(0, 4) + " deg: slipping acceleration (m/s^2)", got, expected, 1e-4);
    EXPECT_NEAR(got / expected, 1.0, 1e-4) << th;
  }
}

TEST(SphereOnIncline, WithoutRollingResistanceItNeverRests) {
  // mu_r = 0: rolls without slip at a = 5/7 g sin(theta) up to tan(theta) = 3.5 mu.
  const double t = 10.0 * kDeg;
  EXPECT_NEAR(incline_acceleration(10.0, {0.2, 0.4, 0.0}) / (5.0 / 7.0 * g * std::sin(t)), 1.0, 1e-3);
}
