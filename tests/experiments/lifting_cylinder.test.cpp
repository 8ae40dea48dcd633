// SPDX-License-Identifier: GPL-3.0-or-later
// A tiny lifting-cylinder test end to end: fill, settle, lift, rest, angle of repose in a broad
// physical range, and the trend with friction (the paper's Fig. 4: more friction, steeper pile).
#include <gtest/gtest.h>

#include <cstdio>

#include "core/error.hpp"
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"
#include "support/tiny_cylinder.hpp"

using namespace demcal;
using namespace demcal::experiments;

namespace {

LiftingCylinderSpec tiny() { return demcal::testing::tiny_cylinder(); }

}  // namespace

TEST(LiftingCylinderExperiment, TinyTestEndToEndGivesAPhysicalAngle) {
  const LiftingCylinderResult r = run_lifting_cylinder(tiny());
  std::printf("tiny lifting cylinder: %zu spheres, %.3f s simulated, %.3g particle-steps in %.1f s\n", r.particles,
              r.simulated_time, r.particle_steps, r.stepping_seconds);
  EXPECT_GT(r.particles, 200u);
  EXPECT_TRUE(r.came_to_rest);
  // Struck off at 15 mm (centres above removed): the top lies within a largest radius of it.
  EXPECT_GT(r.settled_fill_height, 0.0135);
  EXPECT_LT(r.settled_fill_height, 0.015 + 1.5e-3);
  EXPECT_LT(r.aor.pile_height, r.settled_fill_height);  // the column collapsed into a pile
  EXPECT_GT(r.aor.pile_radius, 0.010);
  for (double a : {r.aor.profile.mean_deg, r.aor.cone.mean_deg, r.aor.silhouette.mean_deg}) {
    EXPECT_GT(a, 10.0);
    EXPECT_LT(a, 50.0);
  }
}

TEST(LiftingCylinderExperiment, FrictionlessRollingGivesAFlatterPile) {
  LiftingCylinderSpec rough = tiny(), smooth = tiny();
  smooth.rolling_friction = 0.0;
  const double a_rough = run_lifting_cylinder(rough).aor.cone.mean_deg;
  const double a_smooth = run_lifting_cylinder(smooth).aor.cone.mean_deg;
  EXPECT_GT(a_rough, a_smooth + 3.0);
}

TEST(LiftingCylinderExperiment, BadSpecIsRefused) {
  LiftingCylinderSpec s = tiny();
  s.diameter = 0.005;
  EXPECT_THROW(run_lifting_cylinder(s), InputError);
}
