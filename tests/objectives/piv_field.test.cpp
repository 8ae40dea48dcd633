// SPDX-License-Identifier: GPL-3.0-or-later
// The PIV-field misfit against hand-computed values: vertical only and both components, only
// the nodes valid in both count, the T_c term, and errors for grids that do not match.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "objectives/piv_field.hpp"
#include "objectives/registry.hpp"

using namespace demcal;

namespace {

measure::DisplacementGrid grid(std::vector<double> u, std::vector<double> w, std::vector<unsigned char> valid) {
  measure::DisplacementGrid g = measure::make_displacement_grid(0, 0, 0.01, 0.01, 2, 2);
  g.u = u, g.w = w, g.valid = valid;
  return g;
}

}  // namespace

TEST(PivFieldObjective, HandComputedMisfits) {
  // measured w = -1, -2, -4, (invalid); simulated w = -1.5, -2, -3, -9 (the last node is not common)
  const auto meas = grid({0, 0, 1, 0}, {-1, -2, -4, -8}, {1, 1, 1, 0});
  const auto sim = grid({0, 1, 1, 0}, {-1.5, -2, -3, -9}, {1, 1, 1, 1});
  const objectives::PivFieldObjective vertical({meas});
  const auto r = vertical({sim});
  // sqrt((0.25 + 0 + 1) / 3) / 4
  EXPECT_NEAR(r.misfit, std::sqrt(1.25 / 3) / 4, 1e-12);
  EXPECT_EQ(r.stage_nodes[0], 3);
  // both components: du = 0, 1, 0 -> sqrt((0.25 + 1 + 1) / 3) / max|d| = hypot(1, 4)
  const objectives::PivFieldObjective both({meas}, {true, 0.0});
  EXPECT_NEAR(both({sim}).misfit, std::sqrt(2.25 / 3) / std::hypot(1.0, 4.0), 1e-12);
  // T_c term: 0.5 ((1.2 - 1.0) / 1.0)^2 = 0.02, and two stages average
  const objectives::PivFieldObjective with_tc({meas, meas}, {false, 0.5}, 1.0);
  const auto t = with_tc({sim, meas}, 1.2);
  EXPECT_NEAR(t.tc_term, 0.02, 1e-12);
  EXPECT_NEAR(t.misfit, 0.5 * (std::sqrt(1.25 / 3) / 4 + 0.0) + 0.02, 1e-12);
  EXPECT_NO_THROW(objectives::find_objective("piv_field"));
}

TEST(PivFieldObjective, MismatchedOrEmptyComparisonsAreErrors) {
  const auto meas = grid({0, 0, 0, 0}, {-1, -1, -1, -1}, {1, 1, 0, 0});
  const objectives::PivFieldObjective f({meas});
  EXPECT_THROW(f({}), InputError);
  EXPECT_THROW(f({grid({0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 1, 1})}), InputError);  // no common node
  measure::DisplacementGrid other = meas;
  other.dx = 0.02;
  EXPECT_THROW(f({other}), InputError);
  EXPECT_THROW(objectives::PivFieldObjective({meas}, {false, 1.0}, 0.0), InputError);  // T_c term without T_c
}
