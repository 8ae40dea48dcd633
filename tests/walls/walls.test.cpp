// SPDX-License-Identifier: GPL-3.0-or-later
// Wall geometry (closest point, edges, rims) and wall behaviour in a run: the trapdoor gate that
// opens on schedule with removal of what falls through, and the lifting cylinder.
#include <gtest/gtest.h>

#include <cmath>

#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

TEST(WallGeometry, PlaneIsOneSidedWithItsNormal) {
  const Wall w = make_plane("p", {0, 0, 1}, {0, 0, 2}, 0);
  const WallTouch t = wall_touch(w, {}, false, {5, 3, 1.0009}, 1e-3);
  EXPECT_NEAR(t.overlap, 1e-4, 1e-15);
  EXPECT_EQ(t.n.z, 1.0);
  // Moved by an offset: the plane is now at z = 1.0005.
  EXPECT_NEAR(wall_touch(w, {0, 0, 5e-4}, false, {0, 0, 1.0009}, 1e-3).overlap, 6e-4, 1e-15);
}

TEST(WallGeometry, PlateWithHoleHasEdgesAndOpensOnlyWhenOpen) {
  Wall w = make_plate("floor", {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.05, 0.01, 0);
  w.has_hole = true;
  w.hole_half_u = 0.01;
  w.hole_half_v = 0.01;
  const double r = 1e-3;
  // Above the hole centre: solid while closed, no contact when open.
  EXPECT_NEAR(wall_touch(w, {}, false, {0, 0, 0.9e-3}, r).overlap, 1e-4, 1e-15);
  EXPECT_LT(wall_touch(w, {}, true, {0, 0, 0.9e-3}, r).overlap, 0);
  // Near the hole edge x = 0.01, centre inside the opening and below the plate: touches the edge line.
  const WallTouch edge = wall_touch(w, {}, true, {0.0095, 0, -0.0002}, r);
  EXPECT_NEAR(edge.overlap, r - std::hypot(0.0005, 0.0002), 1e-15);
  EXPECT_NEAR(edge.n.x, -0.0005 / std::hypot(0.0005, 0.0002), 1e-12);
  // Beyond the outer rim nothing holds a sphere up.
  EXPECT_LT(wall_touch(w, {}, false, {0.052, 0, 0.5e-3}, r).overlap, 0);
}

TEST(WallGeometry, CylinderInnerSurfaceAndRim) {
  const Wall w = make_cylinder("c", {0, 0, 0}, {0, 0, 1}, 0.05, 0.1, 0);
  const double r = 1e-3;
  // Inside, 0.5 mm from the surface: overlap 0.5 mm, normal pointing inwards.
  WallTouch t = wall_touch(w, {}, false, {0.0495, 0, 0.05}, r);
  EXPECT_NEAR(t.overlap, 5e-4, 1e-15);
  EXPECT_NEAR(t.n.x, -1.0, 1e-15);
  // Below the rim (cylinder lifted by 10 mm): the rim circle is the closest point.
  t = wall_touch(w, {0, 0, 0.01}, false, {0.0495, 0, 0.0096}, r);
  EXPECT_NEAR(t.overlap, r - std::hypot(5e-4, 4e-4), 1e-15);
  // Far below: free.
  EXPECT_LT(wall_touch(w, {0, 0, 0.01}, false, {0.0495, 0, 0.005}, r).overlap, 0);
}

TEST(TrapdoorGate, SphereRestsOnClosedGateFallsWhenItOpensAndIsCounted) {
  const double R = 1.2e-3, g = 9.81;
  Simulation s = make_sim({0.2, 0.4, 0.3}, 2e-6, {0, 0, -g});
  Wall floor = make_plate("floor", {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.04, 0.01, 0);
  floor.has_hole = true;
  floor.hole_half_u = 0.01;
  floor.hole_half_v = 0.01;
  floor.hole_open_time = 0.01;
  s.add_wall(floor);
  s.add_sink({"below", {-0.05, -0.05, -0.05}, {0.05, 0.05, -0.02}});
  // One sphere over the gate, one on the solid floor beside it.
  s.add_particles({{{0, 0, R}, R, 0}, {{0.02, 0, R}, R, 0}});
  const auto& P = s.world().particles;
  s.run_for(0.0099);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_NEAR(P.x[i].z, R - 8.4849e-8, 2e-10);  // resting (static overlap)
  // After opening, the gate sphere falls freely: z = z0 - g (t - t_open)^2 / 2.
  s.run_for(0.0401);
  int gate = P.x[0].x == 0.0 ? 0 : 1;
  const double t = s.world().time - 0.01;
  EXPECT_NEAR(P.x[gate].z, R - 8.4849e-8 - 0.5 * g * t * t, 2e-5);
  EXPECT_NEAR(P.x[1 - gate].z, R - 8.4849e-8, 2e-10);
  // Keep falling into the sink: removed and counted with its mass.
  s.run_for(0.05);
  ASSERT_EQ(s.world().particles.size(), 1u);
  ASSERT_EQ(s.world().removed.size(), 1u);
  EXPECT_EQ(s.world().removed[0].sink, 0);
  EXPECT_NEAR(s.world().removed[0].mass, sphere_mass(R), 1e-15);
}

TEST(Sink, RemovesEveryParticleWhenAllLeaveAtTheSameRebuildAndRecordsEachOnce) {
  // Five spheres falling side by side into one sink reach it at the same neighbour rebuild; the
  // box then holds none, and the removal record holds each of them once (issue 13, item 6: an
  // empty permutation was read as "no change" and the record grew at every later rebuild).
  const double R = 1.2e-3, g = 9.81;
  Simulation s = make_sim({0.2, 0.4, 0.3}, 2e-6, {0, 0, -g});
  s.add_sink({"below", {-0.05, -0.05, -0.05}, {0.05, 0.05, -0.01}});
  std::vector<ParticleSpec> five;
  for (int k = 0; k < 5; ++k) five.push_back({{-0.02 + 0.01 * k, 0, 0}, R, 0});
  s.add_particles(five);
  s.run_for(0.1);  // 49 mm of free fall: all in the sink by 45 ms, then 55 ms of empty box
  EXPECT_EQ(s.world().particles.size(), 0u);
  ASSERT_EQ(s.world().removed.size(), 5u);
  double mass = 0;
  for (const auto& r : s.world().removed) mass += r.mass;
  EXPECT_NEAR(mass, 5 * sphere_mass(R), 1e-15);
}

TEST(LiftingCylinder, MovesAtItsVelocityGripsASphereAndReleasesItAtTheRim) {
  // Gravity pushes the sphere radially against the inner wall (g along +x), no floor.
  const double R = 1.2e-3, Rc = 0.02, v_lift = 0.008;
  for (double mu : {0.0, 0.4}) {
    Simulation s = make_sim({0.2, mu, 0.0}, 2e-6, {9.81, 0, 0});
    Wall c = make_cylinder("cylinder", {0, 0, 0}, {0, 0, 1}, Rc, 0.03, 0);
    c.motion = {{0, 0, v_lift}, 0.002, kNever};  // starts lifting at t = 2 ms
    s.add_wall(c);
    s.add_particles({{{Rc - R, 0, 0.006}, R, 0}});
    const auto& P = s.world().particles;
    s.run_for(0.1);  // rim at z = 0.784 mm: still below the sphere centre
    EXPECT_NEAR(s.world().walls[0].motion.displacement(s.world().time).z, v_lift * (s.world().time - 0.002), 1e-15);
    if (mu == 0.0) {
      EXPECT_NEAR(P.x[0].z, 0.006, 1e-12);  // frictionless: the wall slides past
    } else {
      // Friction grips the free sphere (no vertical load, mu_r = 0): the contact point moves with
      // the wall, v + c omega = v_lift, and the friction impulse gives m dv = dp, I d omega = c dp,
      // so the sphere climbs at v = 2/7 v_lift while spinning (c omega = 5/7 v_lift).
      EXPECT_NEAR(P.v[0].z / v_lift, 2.0 / 7.0, 1e-3);
      EXPECT_NEAR(-P.omega[0].y * (R - 0.5 * (R - (Rc - P.x[0].x))) / v_lift, 5.0 / 7.0, 2e-3);
    }
  }
  // Frictionless: once the rim rises past the sphere it leaves the cylinder.
  Simulation s = make_sim({0.2, 0.0, 0.0}, 2e-6, {9.81, 0, 0});
  Wall c = make_cylinder("cylinder", {0, 0, 0}, {0, 0, 1}, Rc, 0.03, 0);
  c.motion = {{0, 0, 0.1}, 0.0, kNever};
  s.add_wall(c);
  s.add_particles({{{Rc - R, 0, 0.004}, R, 0}});
  s.run_for(0.045);  // rim at 4.5 mm > 4 mm + ... the sphere slips over the edge
  s.run_for(0.02);
  EXPECT_GT(std::hypot(s.world().particles.x[0].x, s.world().particles.x[0].y), Rc + R);
}
