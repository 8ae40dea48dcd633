// SPDX-License-Identifier: GPL-3.0-or-later
// The staged calibration's chain (calib/stage_chain): an earlier stage's interval carried into a
// later root, against the exact shifts of a plane; its coverage over repeated noisy stages; and the
// joint region of two angles against the analytic extent of its quadratic form.
#include <gtest/gtest.h>
#include <gsl/gsl_cdf.h>

#include <cmath>
#include <random>

#include "calib/stage_chain.hpp"

using namespace demcal::calib;

namespace {

// The sand's angle near the answer: A(p, x) = 10 + 20 p + 50 x, plus each seed's own offset (the
// same packing at every parameter value: common random numbers).
double sand(double p, double x) { return 10 + 20 * p + 50 * x; }

CarryEnds ends(double p, double lo, double hi, double x, const std::vector<double>& offsets) {
  CarryEnds e;
  e.name = "friction", e.value = p, e.lo = lo, e.hi = hi;
  for (double o : offsets) {
    e.ref.push_back(sand(p, x) + o);
    e.at_lo.push_back(sand(lo, x) + o);
    e.at_hi.push_back(sand(hi, x) + o);
  }
  return e;
}

}  // namespace

TEST(StageChain, AnEarlierIntervalMovesTheLaterRootByThePlanesSlopes) {
  // x = 0.2 with its own interval +-0.02; p = 0.4 in [0.35, 0.45]: the root moves by -20 dp / 50
  const CarryEnds e = ends(0.4, 0.35, 0.45, 0.2, {0.7, -1.1, 0.3, 0.1});
  const ChainedRoot r = chain_root(0.2, 0.18, 0.22, 50.0, 0.0, {e}, 0.95, 0.02, 1.0);
  ASSERT_TRUE(r.ok) << r.note;
  ASSERT_EQ(r.carried.size(), 1u);
  const Carried& c = r.carried[0];
  EXPECT_NEAR(c.shift_lo, 0.02, 1e-12);
  EXPECT_NEAR(c.shift_hi, -0.02, 1e-12);
  EXPECT_NEAR(c.shift_lo_se, 0.0, 1e-12);  // the offsets cancel in the pairs
  EXPECT_NEAR(c.dA_dp, 20.0, 1e-9);
  EXPECT_NEAR(c.dx_dp, -0.4, 1e-9);
  EXPECT_EQ(c.pairs, 4);
  EXPECT_NEAR(r.lo, 0.2 - std::hypot(0.02, 0.02), 1e-12);
  EXPECT_NEAR(r.hi, 0.2 + std::hypot(0.02, 0.02), 1e-12);
  EXPECT_DOUBLE_EQ(r.own_lo, 0.18);
}

TEST(StageChain, AParameterOnAPlateauAddsNothingButTheNoiseOfItsPairs) {
  // the later angle does not respond to p (a plateau): the carried part is the pairs' noise alone
  CarryEnds e;
  e.name = "friction", e.value = 0.5, e.lo = 0.3, e.hi = 0.9, e.identified = false;
  e.ref = {20, 21, 19, 20};
  e.at_lo = {20.1, 20.9, 19.0, 20.0};
  e.at_hi = {19.9, 21.1, 19.0, 20.0};
  const ChainedRoot r = chain_root(0.2, 0.18, 0.22, 50.0, 0.0, {e}, 0.95, 0.02, 1.0);
  ASSERT_TRUE(r.ok);
  const double sd = std::sqrt((0.1 * 0.1 + 0.1 * 0.1) / 3);  // the paired differences 0.1, -0.1, 0, 0
  const double noise = gsl_cdf_tdist_Pinv(0.975, 3) * sd / 2 / 50;
  EXPECT_NEAR(r.carried[0].down, noise, 1e-12);
  EXPECT_NEAR(r.hi - 0.2, std::hypot(0.02, noise), 1e-12);
  EXPECT_FALSE(r.carried[0].identified);
}

TEST(StageChain, TheCarriedIntervalHoldsTheTruthAtItsRate) {
  // Repeated staged calibrations: stage 1's estimate p_hat ~ N(p0, s1) with its 95 % interval,
  // stage 2's root at p_hat with its own error ~ N(0, s2) and 95 % interval, 4 seeds at each end
  // with paired noise 0.2 deg. The truth x0 solves A(p0, x0) = T. Coverage of the total interval
  // over 4,000 sets within 93.5-97.5 % (it is slightly conservative by the noise term).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0, 1);
  const double p0 = 0.4, s1 = 0.03, s2 = 0.01, T = 30, z = 1.959964;
  const double x0 = (T - 10 - 20 * p0) / 50;
  int covered = 0, own_covered = 0;
  constexpr int sets = 4000;
  for (int k = 0; k < sets; ++k) {
    const double p = p0 + s1 * n01(rng);
    const double x = (T - 10 - 20 * p) / 50 + s2 * n01(rng);
    CarryEnds e = ends(p, p - z * s1, p + z * s1, x, {0, 0, 0, 0});
    for (auto* v : {&e.at_lo, &e.at_hi})
      for (double& y : *v) y += 0.2 * n01(rng);
    const ChainedRoot r = chain_root(x, x - z * s2, x + z * s2, 50.0, 0.0, {e}, 0.95, -10, 10);
    covered += r.lo <= x0 && x0 <= r.hi;
    own_covered += x - z * s2 <= x0 && x0 <= x + z * s2;
  }
  EXPECT_GE(covered, 0.935 * sets);
  EXPECT_LE(covered, 0.975 * sets);
  EXPECT_LT(own_covered, 0.85 * sets);  // its own alone holds it about 79 % of the time (s1 moves x by 0.012)
}

TEST(StageChain, AnAngleModelIsThePlaneThroughItsPointsWithoutTheColumnsThatDoNotVary) {
  std::vector<PlanePoint> pts;
  for (double p1 : {0.3, 0.4, 0.5})
    for (double p2 : {0.1, 0.2}) pts.push_back({p1, p2, 5 + 12 * p1 + 40 * p2});
  const AngleModel m = fit_angle_model(pts, 30, 1);
  ASSERT_TRUE(m.ok);
  EXPECT_NEAR(m.c[0], 5, 1e-9);
  EXPECT_NEAR(m.c[1], 12, 1e-9);
  EXPECT_NEAR(m.c[2], 40, 1e-9);
  EXPECT_EQ(m.dof, 3);
  std::vector<PlanePoint> glass;  // at rolling friction 0 throughout: a line in p1
  for (double p1 : {0.2, 0.3, 0.4}) glass.push_back({p1, 0.0, 15 + 10 * p1});
  const AngleModel g = fit_angle_model(glass, 20, 1);
  ASSERT_TRUE(g.ok);
  EXPECT_NEAR(g.c[1], 10, 1e-9);
  EXPECT_EQ(g.c[2], 0.0);
  EXPECT_EQ(g.dof, 1);
}

TEST(StageChain, TheJointRegionHasTheExtentOfItsQuadraticForm) {
  // exact angles (no residual: the region is the targets' own spread, s_T = 0.5 deg each), three
  // seed points per value: A = 20 + 10 p1, B = 30 + 5 p1 + 40 p2. Q = d^T M d, M = sum g g^T / s_T^2;
  // the extent along axis i is sqrt(q (M^-1)_ii): (M^-1)_11 = 0.25 * 1600 / 160000, (M^-1)_22 =
  // 0.25 * 125 / 160000.
  std::vector<PlanePoint> a_pts, b_pts;
  for (int rep = 0; rep < 3; ++rep) {
    for (double p1 : {0.3, 0.4, 0.5, 0.6}) a_pts.push_back({p1, 0.0, 20 + 10 * p1});
    for (double p1 : {0.35, 0.4, 0.45})
      for (double p2 : {0.15, 0.2, 0.25}) b_pts.push_back({p1, p2, 30 + 5 * p1 + 40 * p2});
  }
  const AngleModel a = fit_angle_model(a_pts, 24, 0.5), b = fit_angle_model(b_pts, 40, 0.5);
  const JointRegion r = joint_region(a, b, 0.95, 0.1, 0.9, 0.0, 1.0);
  ASSERT_TRUE(r.ok) << r.note;
  EXPECT_NEAR(r.p1, 0.4, 1e-9);
  EXPECT_NEAR(r.p2, (40 - 30 - 5 * 0.4) / 40, 1e-9);
  EXPECT_NEAR(r.threshold, 2 * gsl_cdf_fdist_Pinv(0.95, 2, 10), 1e-9);  // nu = min(12 - 2, 27 - 3)
  const double h1 = std::sqrt(r.threshold * 0.25 * 1600 / 160000), h2 = std::sqrt(r.threshold * 0.25 * 125 / 160000);
  EXPECT_NEAR(r.p1_hi - r.p1, h1, 0.8 / 400 + 1e-9);  // within one grid step of the box
  EXPECT_NEAR(r.p1 - r.p1_lo, h1, 0.8 / 400 + 1e-9);
  EXPECT_NEAR(r.p2_hi - r.p2, h2, 1.0 / 400 + 1e-9);
  EXPECT_NEAR(r.p2 - r.p2_lo, h2, 1.0 / 400 + 1e-9);
  ASSERT_TRUE(r.closed);
  for (const auto& [x, y] : r.boundary) {  // the boundary lies on Q = q
    const double d1 = x - r.p1, d2 = y - r.p2;
    const double q = 4 * ((10 * d1) * (10 * d1) + (5 * d1 + 40 * d2) * (5 * d1 + 40 * d2));
    EXPECT_NEAR(q, r.threshold, 1e-6 * r.threshold);
  }
}

TEST(StageChain, TwoAnglesThatRespondAlikeDoNotFixTwoParameters) {
  std::vector<PlanePoint> a_pts, b_pts;
  for (double p1 : {0.3, 0.4})
    for (double p2 : {0.1, 0.2}) {
      a_pts.push_back({p1, p2, 10 + 10 * p1 + 20 * p2});
      b_pts.push_back({p1, p2, 12 + 10 * p1 + 20 * p2});
    }
  const JointRegion r = joint_region(fit_angle_model(a_pts, 20, 1), fit_angle_model(b_pts, 22, 1), 0.95, 0, 1, 0, 1);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.note.find("do not fix"), std::string::npos);
}
