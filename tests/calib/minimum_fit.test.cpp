// SPDX-License-Identifier: GPL-3.0-or-later
// The noisy-minimum fit (calib/minimum_fit): a parabola's minimiser and its noise interval, and
// "not identified" where the misfit is flat or the interval reaches a bound.
#include <gtest/gtest.h>

#include <cmath>

#include "calib/minimum_fit.hpp"

using demcal::calib::fit_minimum;
using demcal::calib::MisfitPoint;

TEST(MinimumFit, ParabolaMinimiserAndTheRangeWithinTheNoiseOfTheFloor) {
  // m = 0.05 + 2 (x - 0.3)^2 with noise 0.002: the interval is 0.3 +- sqrt(1.96 * 0.002 / 2)
  std::vector<MisfitPoint> p;
  for (double x : {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8}) p.push_back({x, 0.05 + 2 * (x - 0.3) * (x - 0.3), 0.002});
  const auto f = fit_minimum(p, 0.0, 0.8);
  ASSERT_TRUE(f.ok);
  EXPECT_TRUE(f.identified) << f.note;
  EXPECT_NEAR(f.x, 0.3, 1e-9);
  EXPECT_NEAR(f.floor, 0.05, 1e-9);
  const double half = std::sqrt(1.96 * 0.002 / 2);
  EXPECT_NEAR(f.lo, 0.3 - half, 1e-9);
  EXPECT_NEAR(f.hi, 0.3 + half, 1e-9);
  EXPECT_EQ(f.values, 5);
}

TEST(MinimumFit, FlatOrBoundedMisfitIsNotIdentified) {
  // issue 16's landscapes (truth 0.3; the two lab seeds' misfits at one mu_r differ by 0.001-0.011:
  // noise 0.01). Seed 777: a wide interval, but one that holds the truth and not a bound.
  const std::vector<MisfitPoint> s777 = {{0.1, 0.092, 0.01}, {0.2, 0.059, 0.01}, {0.3, 0.047, 0.01},
                                         {0.4, 0.053, 0.01}, {0.5, 0.050, 0.01}, {0.6, 0.059, 0.01}};
  const auto f = fit_minimum(s777, 0.0, 0.8);
  ASSERT_TRUE(f.ok);
  EXPECT_LT(f.lo, 0.3);
  EXPECT_GT(f.hi, 0.3);
  EXPECT_GT(f.hi - f.lo, 0.3);  // nothing like the confident 0.168 of BOBYQA
  // Seed 31337: still falling at 0.6, flat within the noise: not identified
  const std::vector<MisfitPoint> s31337 = {{0.1, 0.122, 0.01}, {0.2, 0.070, 0.01}, {0.3, 0.048, 0.01},
                                           {0.4, 0.043, 0.01}, {0.5, 0.039, 0.01}, {0.6, 0.041, 0.01}};
  const auto h = fit_minimum(s31337, 0.0, 0.8);
  EXPECT_FALSE(h.identified) << h.lo << " " << h.hi;
  EXPECT_FALSE(h.note.empty());
  // a misfit falling to the bound: the interval reaches it
  const std::vector<MisfitPoint> falling = {
      {0.0, 0.5, 0.01}, {0.2, 0.3, 0.01}, {0.4, 0.15, 0.01}, {0.6, 0.06, 0.01}, {0.8, 0.02, 0.01}};
  const auto g = fit_minimum(falling, 0.0, 0.8);
  EXPECT_FALSE(g.identified);
  EXPECT_DOUBLE_EQ(g.hi, 0.8);
  EXPECT_FALSE(fit_minimum({{0.1, 1.0, 0.1}, {0.2, 0.5, 0.1}}, 0.0, 1.0).ok);
}

TEST(MinimumFit, PointsScatteredBeyondTheirNoiseWidenTheInterval) {
  // experiments/joint before the lack-of-fit scaling: a V-shaped weighted misfit whose parabola had
  // a negative floor and an interval [0.317, 0.387] that left out the best evaluation (0.3, 7.05)
  const std::vector<MisfitPoint> v = {{0.05, 328.9, 40.0}, {0.175, 27.41, 6.0}, {0.3, 7.048, 2.2}, {0.425, 11.45, 3.0},
                                      {0.55, 48.6, 8.0},   {0.675, 51.76, 8.0}, {0.8, 50.96, 8.0}, {0.359, 13.74, 3.0}};
  const auto f = fit_minimum(v, 0.05, 0.8);
  ASSERT_TRUE(f.ok);
  EXPECT_GT(f.noise, 2.2);  // scaled up
  EXPECT_NE(f.note.find("lack of fit"), std::string::npos) << f.note;
  EXPECT_LE(f.lo, 0.3) << f.lo << " " << f.hi;
  EXPECT_GE(f.hi, 0.3);
}

// One seed per candidate gives no spread, so the noise is unknown (it was taken as 0, and three
// points then gave a zero-width "identified" interval). Now: three points are not identified; with
// spare points the noise is the scatter about the parabola.
TEST(MinimumFit, UnknownNoiseIsNeverTakenAsZero) {
  const std::vector<MisfitPoint> three = {{0.2, 0.07, 0.0}, {0.3, 0.05, 0.0}, {0.4, 0.06, 0.0}};
  const auto f = fit_minimum(three, 0.0, 0.8);
  ASSERT_TRUE(f.ok);
  EXPECT_FALSE(f.identified) << f.lo << " " << f.hi;
  EXPECT_TRUE(std::isnan(f.noise));
  EXPECT_NE(f.note.find("noise is unknown"), std::string::npos) << f.note;
  // m = 0.05 + 2 (x - 0.3)^2 + d, d = +-0.002 alternating: the noise comes out near 0.002 (not 0)
  std::vector<MisfitPoint> p;
  int k = 0;
  for (double x : {0.1, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5})
    p.push_back({x, 0.05 + 2 * (x - 0.3) * (x - 0.3) + (k++ % 2 ? 0.002 : -0.002), 0.0});
  const auto g = fit_minimum(p, 0.0, 0.8);
  ASSERT_TRUE(g.ok);
  EXPECT_GT(g.noise, 0.001);
  EXPECT_LT(g.noise, 0.004);
  EXPECT_GT(g.hi - g.lo, 0.02);
  EXPECT_NE(g.note.find("taken from the scatter"), std::string::npos) << g.note;
}

// experiments/joint (results/joint, 0.1.0+5c66229): three refinements clustered at 0.33-0.36 with
// small noise took the five-value window, whose parabola opened downwards (c2 = -180 +- 625), so
// the fit said "not identified" though the coarse grid around it (0.175: 24.3, 0.425: 10.4) shows
// the minimum. The window now widens until the curvature is resolved; the truth (0.3) is inside.
TEST(MinimumFit, ClusteredRefinementsWidenTheWindowUntilTheCurvatureIsResolved) {
  const std::vector<MisfitPoint> joint = {
      {0.05, 235.8268, 6.9977},   {0.175, 24.2948, 3.6269},  {0.3, 7.8476, 5.4745},  {0.425, 10.3610, 4.0175},
      {0.55, 24.3912, 9.6444},    {0.675, 31.5650, 27.4828}, {0.8, 24.0844, 2.9481}, {0.345734, 6.6746, 0.3701},
      {0.356703, 8.4158, 0.8376}, {0.330544, 5.6722, 0.3263}};
  const auto f = fit_minimum(joint, 0.05, 0.8);
  ASSERT_TRUE(f.ok);
  EXPECT_TRUE(f.identified) << f.note;
  EXPECT_GT(f.c2, 0);
  EXPECT_GT(f.values, 5);  // widened
  EXPECT_LT(f.lo, 0.3) << f.lo << " " << f.hi;
  EXPECT_GT(f.hi, 0.3) << f.lo << " " << f.hi;
}

// results/joint (98128ee): the joint fit's interval came from the noise of its best evaluation
// alone, a 2-seed standard error (the PIV part 0.0021 there against 0.0096 at the PIV-only fit's
// best): a lucky small spread at one point made the interval narrow. The noise of the minimum is
// now pooled over the evaluations the parabola uses (the root mean square of their noises).
TEST(MinimumFit, TheNoiseOfTheMinimumIsPooledOverTheWindowNotTakenFromOneLuckyPoint) {
  std::vector<MisfitPoint> even, lucky;
  for (double x : {0.1, 0.2, 0.3, 0.4, 0.5}) {
    const double m = 1.0 + 10.0 * (x - 0.3) * (x - 0.3);
    even.push_back({x, m, 0.01});
    lucky.push_back({x, m, x == 0.3 ? 0.001 : 0.01});  // the best evaluation's spread came out small
  }
  const auto e = fit_minimum(even, 0.0, 1.0), l = fit_minimum(lucky, 0.0, 1.0);
  ASSERT_TRUE(e.ok && l.ok);
  EXPECT_NEAR(e.x, 0.3, 1e-9);
  EXPECT_NEAR(l.x, 0.3, 1e-9);
  // pooled: sqrt((4 x 0.01^2 + 0.001^2) / 5) = 0.00895, a width sqrt(0.895) = 0.95 of the even one's
  EXPECT_NEAR(l.noise, std::sqrt((4 * 1e-4 + 1e-6) / 5), 1e-9);
  EXPECT_GT(l.hi - l.lo, 0.9 * (e.hi - e.lo))
      << "[" << l.lo << ", " << l.hi << "] against [" << e.lo << ", " << e.hi << "]";
}
