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
  objectives::PivFieldSettings both_settings;
  both_settings.both_components = true;
  const objectives::PivFieldObjective both({meas}, both_settings);
  EXPECT_NEAR(both({sim}).misfit, std::sqrt(2.25 / 3) / std::hypot(1.0, 4.0), 1e-12);
  // T_c term: 0.5 ((1.2 - 1.0) / 1.0)^2 = 0.02, and two stages average
  objectives::PivFieldSettings tc_settings;
  tc_settings.tc_weight = 0.5;
  const objectives::PivFieldObjective with_tc({meas, meas}, tc_settings, 1.0);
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
  objectives::PivFieldSettings tc_only;
  tc_only.tc_weight = 1.0;
  EXPECT_THROW(objectives::PivFieldObjective({meas}, tc_only, 0.0), InputError);  // T_c term without T_c
}

// Issue 16 item 4: frame and zone weights, and each frame's error per zone, by hand on a row of
// nodes at x = -25, -15, -5, 5, 15, 25 mm with zones |x| < 10 mm (gate), < 20 mm (flanks), beyond.
TEST(PivFieldObjective, FrameAndZoneWeightsAndTheErrorPerZone) {
  auto row = [](std::vector<double> w) {
    measure::DisplacementGrid g = measure::make_displacement_grid(-0.025, 0, 0.01, 0.01, 6, 1);
    g.w = w, g.u.assign(6, 0.0), g.valid.assign(6, 1);
    return g;
  };
  const auto meas = row({-1, -1, -2, -2, -1, -1});
  const auto sim = row({-1, -0.5, -1, -2, -1.5, -1});  // dw: 0, 0.5, 1, 0, -0.5, 0; max |w_meas| = 2
  objectives::PivFieldSettings zoned;
  zoned.zone_edges = {0.010, 0.020};
  EXPECT_EQ(objectives::zone_names(zoned.zone_edges), (std::vector<std::string>{"gate", "flanks", "outside"}));
  const auto r = objectives::PivFieldObjective({meas, meas}, zoned)({sim, meas});
  // unweighted: the plain formula; per zone: gate sqrt((1 + 0) / 2) / 2, flanks sqrt(0.5 / 2) / 2, outside 0
  EXPECT_NEAR(r.stage_errors[0], std::sqrt(1.5 / 6) / 2, 1e-15);
  EXPECT_NEAR(r.zone_errors[0][0], std::sqrt(0.5) / 2, 1e-15);
  EXPECT_NEAR(r.zone_errors[0][1], std::sqrt(0.25) / 2, 1e-15);
  EXPECT_EQ(r.zone_errors[0][2], 0.0);
  EXPECT_EQ(r.zone_errors[1][0], 0.0);
  // every weight 1 is the unweighted misfit to the last bit
  objectives::PivFieldSettings ones = zoned;
  ones.frame_weights = {1, 1}, ones.zone_weights = {1, 1, 1};
  const objectives::PivFieldObjective plain({meas, meas});
  EXPECT_EQ(objectives::PivFieldObjective({meas, meas}, ones)({sim, meas}).misfit, plain({sim, meas}).misfit);
  // only the gate zone, only the first frame: e = sqrt((1 + 0) / 2) / 2
  objectives::PivFieldSettings gate = zoned;
  gate.zone_weights = {1, 0, 0}, gate.frame_weights = {1, 0};
  EXPECT_NEAR(objectives::PivFieldObjective({meas, meas}, gate)({sim, meas}).misfit, std::sqrt(0.5) / 2, 1e-15);
  // frames weighted 3 : 1 -> (3 e_1 + e_2) / 4 with e_2 = 0
  objectives::PivFieldSettings frames;
  frames.frame_weights = {3, 1};
  EXPECT_NEAR(objectives::PivFieldObjective({meas, meas}, frames)({sim, meas}).misfit, 0.75 * std::sqrt(1.5 / 6) / 2,
              1e-15);
  // refused: counts, signs, edges
  objectives::PivFieldSettings bad = zoned;
  bad.zone_weights = {1, 1};
  EXPECT_THROW(objectives::PivFieldObjective({meas}, bad), InputError);
  bad = zoned, bad.frame_weights = {1, 1};
  EXPECT_THROW(objectives::PivFieldObjective({meas}, bad), InputError);
  bad = zoned, bad.zone_weights = {1, -1, 1};
  EXPECT_THROW(objectives::PivFieldObjective({meas}, bad), InputError);
  bad = zoned, bad.zone_weights = {0, 0, 0};
  EXPECT_THROW(objectives::PivFieldObjective({meas}, bad), InputError);
  bad = {}, bad.zone_edges = {0.02, 0.01};
  EXPECT_THROW(objectives::PivFieldObjective({meas}, bad), InputError);
}

// Issue 16 item 2: the lab field's own PIV noise weights the subsets. q_n = 1 / max(1 - ZNCC, 1e-3)
// by hand; equal ZNCC everywhere changes nothing; a measured field without ZNCC is refused.
TEST(PivFieldObjective, ZnccWeightsTheSubsetsByThePivsOwnNoise) {
  auto meas = grid({0, 0, 0, 0}, {-4, -4, -4, -4}, {1, 1, 1, 1});
  const auto sim = grid({0, 0, 0, 0}, {-4, -4, -3, -2}, {1, 1, 1, 1});  // off where the PIV is poor
  meas.zncc = {0.9995, 0.99, 0.8, 0.5};
  objectives::PivFieldSettings s;
  s.zncc_weights = true;
  const objectives::PivFieldObjective weighted({meas}, s), plain({meas});
  const double q[4] = {1000, 100, 5, 2};  // 1 / max(1 - ZNCC, 1e-3)
  const double expected = std::sqrt((q[2] * 1 + q[3] * 4) / (q[0] + q[1] + q[2] + q[3])) / 4;
  EXPECT_NEAR(weighted({sim}).misfit, expected, 1e-12);
  EXPECT_NEAR(plain({sim}).misfit, std::sqrt(5.0 / 4) / 4, 1e-12);
  EXPECT_LT(weighted({sim}).misfit, 0.2 * plain({sim}).misfit);
  meas.zncc.assign(4, 0.95);
  EXPECT_NEAR(objectives::PivFieldObjective({meas}, s)({sim}).misfit, plain({sim}).misfit, 1e-15);
  meas.zncc.clear();
  try {
    objectives::PivFieldObjective({meas}, s);
    ADD_FAILURE() << "a field without ZNCC was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("zncc_weights needs each subset's ZNCC"), std::string::npos) << e.what();
  }
}
