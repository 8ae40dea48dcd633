// SPDX-License-Identifier: GPL-3.0-or-later
// Box shaking (Simulation::shake_box, world.hpp BoxShaking), the drive of tap compaction: simulated
// in the box's frame, a free sphere follows the analytic relative motion, and a sphere resting on
// the floor leaves it exactly when the box's downward acceleration exceeds g (tap intensity > 1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {
constexpr double kG = 9.81, kPi = 3.14159265358979323846;
}

TEST(BoxShaking, FreeSphereFollowsTheAnalyticMotionRelativeToTheBox) {
  // Box acceleration A w^2 sin(w t) for two cycles, so the box moves u(t) = A (w t - sin w t) and is
  // at rest again after them: relative to the box a free sphere is at z0 - g t^2 / 2 - u(t), and its
  // relative velocity is -g t once the shaking is over.
  const double A = 5e-4, f = 40.0, w = 2 * kPi * f, z0 = 0.02, dt = 2e-6;
  Simulation s = make_sim({}, dt, {0, 0, -kG});
  s.add_particles({{{0, 0, z0}, 1e-3, 0}});
  s.shake_box({0, 0, A}, f, 0.0, 2);
  double worst = 0.0;
  s.add_observer(1, [&](const World& wd) {
    const double t = wd.time;
    const double u = t < 2 / f ? A * (w * t - std::sin(w * t)) : A * 4 * kPi;
    worst = std::max(worst, std::abs(wd.particles.x[0].z - (z0 - 0.5 * kG * t * t - u)));
  });
  s.run_for(0.06);  // 2 cycles (50 ms) and 10 ms after
  std::printf("free sphere in a shaken box: largest position error %.3g m over 60 ms\n", worst);
  EXPECT_LT(worst, 1e-9);  // m; velocity Verlet's error for a smooth drive: O(dt^2) ~ 1e-11 here
  EXPECT_NEAR(s.world().particles.v[0].z, -kG * s.world().time, 1e-9);
  EXPECT_NEAR(s.world().particles.v[0].x, 0.0, 1e-15);
}

TEST(BoxShaking, ASphereOnTheFloorLiftsOffOnlyAboveOneG) {
  // Resting on the floor, the sphere is pressed by m (g + a_box(t)) with a_box = Gamma g sin(w t):
  // it leaves the floor when sin(w t) < -1 / Gamma, first at w t = pi + asin(1 / Gamma) (7 T / 12
  // for Gamma = 2), and never for Gamma < 1.
  const double R = 1.2e-3, f = 30.0, w = 2 * kPi * f;
  for (double gamma : {0.8, 2.0}) {
    Simulation s = make_sim({}, 2e-6, {0, 0, -kG});
    s.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, 0));
    s.add_particles({{{0, 0, R}, R, 0}});
    s.run_for(0.02);  // settle onto the floor
    const double t0 = s.world().time;
    s.shake_box({0, 0, gamma * kG / (w * w)}, f, t0, 1);
    double first_flight = -1.0, max_gap = -1.0;
    s.add_observer(1, [&](const World& wd) {
      const double gap = wd.particles.x[0].z - R;
      max_gap = std::max(max_gap, gap);
      if (gap > 0 && first_flight < 0) first_flight = wd.time - t0;
    });
    s.run_for(1.0 / f);
    if (gamma < 1) {
      EXPECT_LT(max_gap, 0.0) << "Gamma " << gamma << ": the sphere left the floor";
      EXPECT_LT(first_flight, 0.0);
    } else {
      const double expected = (kPi + std::asin(1.0 / gamma)) / w;  // 19.4 ms
      ASSERT_GT(first_flight, 0.0) << "Gamma " << gamma << ": the sphere never left the floor";
      std::printf("Gamma %.1f: lift-off at %.4f ms, analytic %.4f ms\n", gamma, 1e3 * first_flight, 1e3 * expected);
      // The contact unloads quasi-statically (its period, ~0.1 ms, is far below the drive's 33 ms):
      // the lift-off is within 1 % of the period of the analytic instant.
      EXPECT_NEAR(first_flight, expected, 0.01 / f);
      EXPECT_GT(max_gap, 1e-6);
    }
  }
}

TEST(BoxShaking, RefusesANonFiniteOrNegativeDrive) {
  Simulation s = make_sim({}, 2e-6, {0, 0, -kG});
  EXPECT_THROW(s.shake_box({0, 0, NAN}, 30, 0, 1), InputError);
  EXPECT_THROW(s.shake_box({0, 0, 1e-4}, 0, 0, 1), InputError);
  EXPECT_THROW(s.shake_box({0, 0, 1e-4}, 30, 0, -1), InputError);
}
