// SPDX-License-Identifier: GPL-3.0-or-later
// The size bridge's arithmetic (calib/size_bridge): the bridged value and its two parts against a
// hand computation on an exact line with known noise, and the planned half-width of more seeds
// against the same formula refitted with them.
#include <gtest/gtest.h>

#include <cmath>

#include "calib/size_bridge.hpp"

using namespace demcal::calib;

namespace {

// the fit at x = 0.08 (30 mm): root 0.2, slope 50 deg per unit, the simulations' interval +-0.02
RootFit thirty_mm() {
  RootFit f;
  f.ok = true, f.bounded = f.sim_bounded = true;
  f.root = 0.2, f.slope = 50.0, f.var_slope = 4.0;  // se 2 deg per unit
  f.sim_lo = 0.18, f.sim_hi = 0.22;
  return f;
}

// angles A + B x with the residuals +-r (their sd known): 4 seeds at 0.08, 2 at 0.053
std::vector<SeedPoints> points() {
  const double A = 32.0, B = -37.5, r = 1.0;
  return {{0.08, {A + B * 0.08 + r, A + B * 0.08 - r, A + B * 0.08 + r, A + B * 0.08 - r}},
          {0.0533, {A + B * 0.0533 + r, A + B * 0.0533 - r}}};
}

}  // namespace

TEST(SizeBridge, TheBridgedValueAndItsTwoPartsAreTheHandComputation) {
  const double x_fit = 0.08, x_lab = 0.024, z = 1.959964;
  const BridgeFit f = bridge_fit(points(), thirty_mm(), 0.2, x_fit, x_lab, 0.02, 1.0);
  ASSERT_TRUE(f.ok) << f.note;
  EXPECT_NEAR(f.line.b, -37.5, 1e-9);
  // residuals +-1 at 6 points, 2 coefficients: s2 = 6 / 4; Sxx of 4 at 0.08 and 2 at 0.0533
  const double s2 = 6.0 / 4.0, xbar = (4 * 0.08 + 2 * 0.0533) / 6;
  const double Sxx = 4 * std::pow(0.08 - xbar, 2) + 2 * std::pow(0.0533 - xbar, 2);
  const double delta = -37.5 * (x_lab - x_fit), se_delta = std::fabs(x_lab - x_fit) * std::sqrt(s2 / Sxx);
  EXPECT_NEAR(f.delta, delta, 1e-9);
  EXPECT_NEAR(f.se_delta, se_delta, 1e-9);
  EXPECT_NEAR(f.value_lab, 0.2 - delta / 50.0, 1e-12);
  const double se_fit = 0.02 / z, se_sim = std::sqrt(se_fit * se_fit + std::pow(se_delta / 50, 2) +
                                                     std::pow(delta * 2.0 / (50.0 * 50.0), 2));
  EXPECT_NEAR(f.sim_half, z * se_sim, 1e-12);
  EXPECT_NEAR(f.se_pile, std::sqrt(s2) / 50.0, 1e-12);
  EXPECT_NEAR(f.total_half, z * std::hypot(se_sim, std::sqrt(s2) / 50.0), 1e-12);
  EXPECT_TRUE(f.identified);
}

TEST(SizeBridge, ThePlannedHalfWidthIsTheFormulaWithTheMoreSeeds) {
  const double x_fit = 0.08, x_lab = 0.024;
  const std::vector<SeedPoints> at = points();
  const BridgeFit now = bridge_fit(at, thirty_mm(), 0.2, x_fit, x_lab, 0.02, 1.0);
  EXPECT_NEAR(planned_sim_half(at, thirty_mm(), x_fit, x_lab, 0.024, 0), now.sim_half, 1e-12);
  // 4 more seeds at the lab's x: by hand, the same s2 over the wider Sxx
  const double s2 = now.line.s2;
  double n = 10, sx = 4 * 0.08 + 2 * 0.0533 + 4 * 0.024, sxx = 4 * 0.0064 + 2 * 0.0533 * 0.0533 + 4 * 0.024 * 0.024;
  const double Sxx = sxx - sx * sx / n, se_delta = (x_fit - x_lab) * std::sqrt(s2 / Sxx);
  const double se_fit = 0.02 / 1.959964, delta = now.delta;
  const double want =
      1.959964 * std::sqrt(se_fit * se_fit + std::pow(se_delta / 50, 2) + std::pow(delta * 2.0 / 2500.0, 2));
  EXPECT_NEAR(planned_sim_half(at, thirty_mm(), x_fit, x_lab, 0.024, 4), want, 1e-12);
  // seeds at the lab's size narrow it more than as many at the fit's own
  EXPECT_LT(planned_sim_half(at, thirty_mm(), x_fit, x_lab, 0.024, 4),
            planned_sim_half(at, thirty_mm(), x_fit, x_lab, 0.08, 4));
}
