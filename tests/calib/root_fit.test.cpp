// SPDX-License-Identifier: GPL-3.0-or-later
// Inverse prediction of a noisy root (calib/root_fit): the 95 % Fieller interval covers the true
// root in 95 % of repeated noisy data sets (checked over 2,000 sets: within 93.5-96.5 %, about
// three binomial standard deviations), a flat response is reported as not identified, and an exact
// line gives its root.
#include <gtest/gtest.h>

#include <random>

#include "calib/root_fit.hpp"

using demcal::calib::fit_root;
using demcal::calib::RootFit;
using demcal::calib::SeedPoints;

namespace {

// AoR-like response y = 20 + 20 x deg with seed noise sd 1 deg, K seeds at each x.
std::vector<SeedPoints> data(std::mt19937_64& rng, const std::vector<double>& xs, int K, double slope = 20.0) {
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<SeedPoints> out;
  for (double x : xs) {
    SeedPoints p{x, {}};
    for (int k = 0; k < K; ++k) p.y.push_back(20.0 + slope * x + noise(rng));
    out.push_back(p);
  }
  return out;
}

}  // namespace

TEST(RootFit, FiellerIntervalCoversTheTrueRootAtItsStatedLevel) {
  std::mt19937_64 rng(12345);
  const double target = 26.0, truth = 0.3;  // 20 + 20 * 0.3
  int covered = 0, bounded = 0;
  const int trials = 2000;
  double width = 0;
  for (int k = 0; k < trials; ++k) {
    const RootFit r = fit_root(data(rng, {0.1, 0.25, 0.35, 0.5}, 2), target, 0.0, 0.95, 0.0, 1.0);
    ASSERT_TRUE(r.ok);
    bounded += r.bounded;
    covered += r.lo <= truth && truth <= r.hi;
    width += r.hi - r.lo;
  }
  const double coverage = static_cast<double>(covered) / trials;
  std::printf("root fit: coverage %.3f over %d sets (bounded %d), mean width %.4f\n", coverage, trials, bounded,
              width / trials);
  EXPECT_GT(coverage, 0.935);
  EXPECT_LT(coverage, 0.965);
}

TEST(RootFit, FlatResponseIsNotIdentifiedAndAnExactLineGivesItsRoot) {
  std::mt19937_64 rng(7);
  const RootFit flat = fit_root(data(rng, {0.1, 0.3, 0.5}, 2, 0.0), 26.0, 0.0, 0.95, 0.0, 1.0);
  EXPECT_TRUE(flat.ok);
  EXPECT_FALSE(flat.bounded);
  EXPECT_EQ(flat.lo, 0.0);
  EXPECT_EQ(flat.hi, 1.0);
  EXPECT_NE(flat.note.find("do not identify"), std::string::npos);

  std::vector<SeedPoints> exact = {{0.1, {22.0, 22.0}}, {0.2, {24.0, 24.0}}, {0.4, {28.0, 28.0}}};
  const RootFit r = fit_root(exact, 26.0, 0.0, 0.95, 0.0, 1.0);
  EXPECT_TRUE(r.bounded);
  EXPECT_NEAR(r.root, 0.3, 1e-12);
  EXPECT_NEAR(r.slope, 20.0, 1e-9);
  EXPECT_LT(r.hi - r.lo, 1e-6);
  // the target's own uncertainty widens the interval: +-1 deg over 20 deg per unit ~ +-0.05 x t
  const RootFit wide = fit_root(exact, 26.0, 1.0, 0.95, 0.0, 1.0);
  EXPECT_GT(wide.hi - wide.lo, 0.1);
  EXPECT_FALSE(fit_root({{0.2, {24.0, 25.0}}}, 26.0, 0.0, 0.95, 0.0, 1.0).ok);  // one value: no line
}

// The default calibration's own evaluations (demcal calibrate, 7200287): four search points and
// three final points of 4 seeds clustered within 0.006 of the root. The five values nearest the
// root span 0.19-0.20 only: their slope is not significant against 1.5 deg of seed noise, and the
// answer was "not identified" although the search had seen 0.176 and 0.3. The window now takes in
// farther values until the slope is significant.
TEST(RootFit, FinalPointsClusteredAtTheRootStillGiveAnInterval) {
  const std::vector<SeedPoints> evs = {{0.2, {28.198, 31.171}},
                                       {0.3, {32.931, 32.119}},
                                       {0.17588948797916198, {28.697, 27.871}},
                                       {0.19684174359270873, {26.829, 31.568}},
                                       {0.18985229633120274, {27.211, 28.094, 30.826, 28.045}},
                                       {0.19521078381180013, {28.774, 30.049, 29.474, 27.352}},
                                       {0.19441407558011253, {29.251, 28.733, 30.303, 30.094}}};
  const RootFit r = fit_root(evs, 29.0, 0.0, 0.95, 0.0, 1.0);
  std::printf("root %.4f [%.4f, %.4f], slope %.1f deg per unit, %d seed points at %d values\n", r.root, r.lo, r.hi,
              r.slope, r.points, r.values);
  EXPECT_TRUE(r.bounded) << r.note;
  EXPECT_GT(r.values, 5);
  EXPECT_LT(r.hi - r.lo, 0.2);
  EXPECT_GT(r.root, 0.15);
  EXPECT_LT(r.root, 0.25);
}
