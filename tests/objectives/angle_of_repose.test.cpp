// SPDX-License-Identifier: GPL-3.0-or-later
// The angle-of-repose misfit against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "objectives/angle_of_repose.hpp"
#include "objectives/registry.hpp"

using namespace demcal;
using namespace demcal::objectives;

TEST(AngleOfReposeObjective, MeanMisfitAndStandardError) {
  const AngleOfReposeObjective f(29.0);
  // Seeds give 28, 30, 31: mean 29.667, misfit 0.4444, s = 1.5275, standard error 0.8819.
  const AngleOfReposeMisfit m = f({28.0, 30.0, 31.0});
  EXPECT_NEAR(m.mean_deg, 89.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.misfit, 4.0 / 9.0, 1e-12);
  EXPECT_NEAR(m.standard_error, std::sqrt(7.0 / 3.0 / 3.0), 1e-12);
  EXPECT_EQ(f({29.0}).misfit, 0.0);
  EXPECT_EQ(f({29.0}).standard_error, 0.0);
}

TEST(AngleOfReposeObjective, BadInputAndRegistry) {
  EXPECT_THROW(AngleOfReposeObjective(95.0), InputError);
  EXPECT_THROW(AngleOfReposeObjective(29.0)({}), InputError);
  EXPECT_THROW(AngleOfReposeObjective(29.0)({NAN}), InputError);
  EXPECT_EQ(find_objective("angle_of_repose").name, "angle_of_repose");
  EXPECT_THROW(find_objective("piv"), InputError);
}
