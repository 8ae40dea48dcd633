// SPDX-License-Identifier: GPL-3.0-or-later
// The tiny lifting-cylinder test used by the CI tests: D = 20 mm, fill 15 mm (about 300 spheres),
// lifted at 50 mm/s instead of the lab's 8 mm/s to keep it short.
#pragma once
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"

namespace demcal::testing {

inline experiments::LiftingCylinderSpec tiny_cylinder() {
  experiments::LiftingCylinderSpec s;
  s.diameter = 0.020;
  s.fill_height = 0.015;
  s.lift_speed = 0.05;
  return s;
}

// The same test as the body of a study file's [test] table (with a fixed preparation friction, so
// that one packing per seed serves every candidate). A macro, so that each study text below is one
// literal; kTinyTestTable is it with its header.
#define DEMCAL_TINY_TEST_FIELDS \
  "diameter = 0.020\nfill_height = 0.015\nlift_speed = 0.05\nprep_friction = 0.4\nprep_rolling_friction = 0.3\n"
inline constexpr const char* kTinyTestTable = "\n[test]\n" DEMCAL_TINY_TEST_FIELDS;

// The tiny test followed by [evaluation] with one seed.
inline constexpr const char* kTinyStudyOneSeed = "\n[test]\n" DEMCAL_TINY_TEST_FIELDS R"([evaluation]
seeds = [1]
)";

// A one-parameter secant calibration of rolling_friction on the tiny test: 2 search seeds, a
// budget of 3 evaluations, 3 seeds at the final point.
// Its [[parameter]] table (a macro, like the test's fields, for studies that vary the rest).
#define DEMCAL_TINY_ROLLING_FRICTION_PARAMETER \
  "[[parameter]]\nname = \"rolling_friction\"\nlo = 0.0\nhi = 1.0\ninitial = 0.2\n"
inline constexpr const char* kTinySecantStudy = "\n[test]\n" DEMCAL_TINY_TEST_FIELDS R"([evaluation]
seeds = [1, 2]
[calibration]
max_evaluations = 3
final_seeds = 3
target_aor = 26.0
)" DEMCAL_TINY_ROLLING_FRICTION_PARAMETER;

}  // namespace demcal::testing
