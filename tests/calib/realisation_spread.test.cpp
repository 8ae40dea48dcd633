// SPDX-License-Identifier: GPL-3.0-or-later
// The lab is one realisation (issue 26), in both fits, on synthetic data with a known answer:
// - root fit (calib/root_fit): an angle-like response y = 20 + 20 x + e (seed noise sd 1 deg), and a
//   lab target that is one more realisation at the truth, T = 20 + 20 x_true + e_lab. The Fieller
//   interval that counts only the simulated seeds covers the truth far below its stated 95 %; with
//   lab_realisations = 1 it covers it at 95 % (within 93.5-96.5 % over 2,000 sets: three binomial
//   standard deviations).
// - minimum fit (calib/minimum_fit): fields f_k(x) = x + e_k on K seeds and a lab field
//   L = x_true + e_L (sd 0.1 in x); misfits are squared distances. The answer x* = x_true + e_L -
//   mean e_k, each seed's own answer x_true + e_L - e_k; the interval joined with the lab's part
//   covers the truth at 95 % (93.5-96.5 %), the simulations' own interval far less.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calib/minimum_fit.hpp"
#include "calib/root_fit.hpp"

using namespace demcal::calib;

TEST(RealisationSpread, TheRootIntervalHoldsTheTruthWhenTheLabAngleIsOneRealisation) {
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> e(0.0, 1.0);
  const double truth = 0.3;
  const int trials = 2000;
  int sim_covered = 0, covered = 0;
  double width = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<SeedPoints> evs;
    for (double x : {0.1, 0.2, 0.25, 0.35, 0.4}) {
      SeedPoints p{x, {}};
      for (int s = 0; s < 4; ++s) p.y.push_back(20 + 20 * x + e(rng));
      evs.push_back(p);
    }
    const double target = 20 + 20 * truth + e(rng);  // the lab's one pile
    const RootFit r = fit_root(evs, target, 0.0, 0.95, 0.0, 1.0, 1);
    ASSERT_TRUE(r.ok);
    sim_covered += r.sim_lo <= truth && truth <= r.sim_hi;
    covered += r.lo <= truth && truth <= r.hi;
    width += r.hi - r.lo;
    EXPECT_NEAR(r.lab_sd, r.residual_sd, 1e-12);  // one pile: the seed-level spread
    EXPECT_LE(r.lo, r.sim_lo + 1e-12);
    EXPECT_GE(r.hi, r.sim_hi - 1e-12);
  }
  const double c = static_cast<double>(covered) / trials, cs = static_cast<double>(sim_covered) / trials;
  std::printf(
      "VERIFY | root fit, lab = one realisation | coverage %.3f (simulations only %.3f), mean width %.4f | "
      "0.935-0.965\n",
      c, cs, width / trials);
  EXPECT_GT(c, 0.935);
  EXPECT_LT(c, 0.965);
  EXPECT_LT(cs, 0.80);  // the old interval: confident and wrong one time in four or more
}

TEST(RealisationSpread, PlannedHalfWidthShrinksWithLabPilesAndSeedsAsItsFormulaSays) {
  // a noiseless line gives var_line = 0: the half-width is t s / |b| / sqrt(N)
  const std::vector<SeedPoints> evs = {{0.1, {21.0, 23.0}}, {0.2, {23.0, 25.0}}, {0.4, {27.0, 29.0}}};
  const RootFit r = fit_root(evs, 26.0, 0.0, 0.95, 0.0, 1.0, 1);
  ASSERT_TRUE(r.ok);
  const double s = r.residual_sd, t = r.t_quantile, b = r.slope;
  const double line = r.var_intercept + 2 * r.root * r.cov_intercept_slope + r.root * r.root * r.var_slope;
  EXPECT_NEAR(r.planned_half_width(1, 1), t / b * std::sqrt(line + s * s), 1e-12);
  EXPECT_NEAR(r.planned_half_width(1, 4), t / b * std::sqrt(line + s * s / 4), 1e-12);
  EXPECT_NEAR(r.planned_half_width(2, 1), t / b * std::sqrt(line / 2 + s * s), 1e-12);
  EXPECT_NEAR(r.planned_half_width(1, 0), t / b * std::sqrt(line), 1e-12);
  // a given target standard error with lab_realisations = 0: the old interval, and sim == total
  const RootFit exact = fit_root(evs, 26.0, 0.5, 0.95, 0.0, 1.0, 0);
  EXPECT_EQ(exact.lo, exact.sim_lo);
  EXPECT_EQ(exact.hi, exact.sim_hi);
  EXPECT_NEAR(exact.target_sd, 0.5, 1e-15);
}

TEST(RealisationSpread, ARootBeyondTheRangeIsNotIdentified) {
  // issue 30 item 20: a target of 89 deg on a line of 20 + 20 x: root 3.45, far beyond [0, 1]
  const std::vector<SeedPoints> evs = {{0.1, {21.0, 23.0}}, {0.2, {23.0, 25.0}}, {0.4, {27.0, 29.0}}};
  const RootFit far = fit_root(evs, 89.0, 0.0, 0.95, 0.0, 1.0, 1);
  ASSERT_TRUE(far.ok);
  EXPECT_GT(far.root, 1.0);
  EXPECT_FALSE(far.identified_in(0.0, 1.0));
  const RootFit near = fit_root(evs, 26.0, 0.0, 0.95, 0.0, 1.0, 0);
  EXPECT_TRUE(near.identified_in(0.0, 1.0));
}

namespace {
// The misfit curve of a field f(x) = x + offset against the lab L: (x + offset - L)^2 + floor, on
// the grid of a study.
std::vector<MisfitPoint> curve(double offset, double lab, double noise) {
  std::vector<MisfitPoint> c;
  for (int i = 0; i <= 8; ++i) {
    const double x = 0.1 * i, d = x + offset - lab;
    c.push_back({x, 0.01 + d * d, noise});
  }
  return c;
}
}  // namespace

TEST(RealisationSpread, EachSeedFittedAloneGivesTheLabRealisationsSpreadOfTheAnswer) {
  std::mt19937_64 rng(99);
  const double sigma = 0.1, truth = 0.4;
  std::normal_distribution<double> e(0.0, sigma);
  const int trials = 2000, K = 6;
  int covered = 0, sim_covered = 0;
  double sd_sum = 0;
  for (int k = 0; k < trials; ++k) {
    const double lab = truth + e(rng);
    std::vector<double> off(K);
    double mean = 0;
    for (double& o : off) o = e(rng), mean += o / K;
    std::vector<std::vector<MisfitPoint>> seeds;
    for (double o : off) seeds.push_back(curve(o, lab, 0.0));
    // the ensemble: its misfit noise is that of the mean field (small next to the lab's part)
    const MinimumFit sim = fit_minimum(curve(mean, lab, 1e-4), 0.0, 0.8);
    ASSERT_TRUE(sim.ok);
    const RealisationSpread s = realisation_spread(seeds, 0.0, 0.8, 1);
    ASSERT_EQ(s.seeds, K);
    const MinimumFit f = with_lab_realisation(sim, s, 0.0, 0.8);
    sd_sum += s.sd;
    covered += f.lo <= truth && truth <= f.hi;
    sim_covered += sim.lo <= truth && truth <= sim.hi;
  }
  const double c = static_cast<double>(covered) / trials, cs = static_cast<double>(sim_covered) / trials;
  std::printf(
      "VERIFY | minimum fit, lab = one realisation | coverage %.3f (simulations only %.3f), mean seed-answer sd "
      "%.4f (true 0.1) | 0.935-0.965\n",
      c, cs, sd_sum / trials);
  EXPECT_GT(c, 0.935);
  EXPECT_LT(c, 0.975);  // the join with the simulations' interval can only add
  EXPECT_LT(cs, 0.5);
  EXPECT_NEAR(sd_sum / trials, sigma * 0.95, 0.01);  // E[s] = c4(6) sigma = 0.951 sigma
}

TEST(RealisationSpread, OneSeedLeavesTheSpreadUnknownAndSaysSo) {
  const MinimumFit sim = fit_minimum(curve(0.0, 0.3, 1e-3), 0.0, 0.8);
  const RealisationSpread s = realisation_spread({curve(0.0, 0.3, 0.0)}, 0.0, 0.8, 1);
  EXPECT_EQ(s.seeds, 1);
  const MinimumFit f = with_lab_realisation(sim, s, 0.0, 0.8);
  EXPECT_EQ(f.lo, sim.lo);
  EXPECT_EQ(f.hi, sim.hi);
  EXPECT_NE(f.note.find("unknown"), std::string::npos);
  // a wide lab part: not identified by this measurement
  RealisationSpread wide = s;
  wide.seeds = 3, wide.sd = 0.2, wide.t = 4.3, wide.half = wide.planned_half_width(1, 1);
  const MinimumFit g = with_lab_realisation(sim, wide, 0.0, 0.8);
  EXPECT_FALSE(g.identified);
  EXPECT_NE(g.note.find("not identified by this measurement"), std::string::npos);
}

// The photograph (issue 26): piles whose flanks scatter by sigma_f = 3 deg about the pile's mean,
// which itself scatters by 0.8 deg about 20 + 20 x; a candidate's angle is the mean of its pile's 8
// flanks (4 views), the lab's photograph the mean of 2 flanks of one pile at the truth. With s_m
// from the piles' pooled flank spread (photo_view_error, with its 7 degrees of freedom per pile)
// the interval covers the truth at 95 % (93.5-96.5 % over 2,000 sets); with the photograph's own
// |left - right| / 2 it did not. photo_error keeps the photograph's own where its flanks differ
// beyond the piles' (an F test at 99 %: about 1 % of these photographs).
TEST(RealisationSpread, APhotographsViewSpreadPooledOverThePilesGivesTheStatedCoverage) {
  std::mt19937_64 rng(29);
  std::normal_distribution<double> pile(0.0, 0.8), flank(0.0, 3.0);
  const double truth = 0.3;
  const int trials = 2000;
  int covered = 0, covered_own = 0, used_own = 0;
  double width = 0, width_own = 0, s_m = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<SeedPoints> evs;
    std::vector<double> spreads;
    for (double x : {0.1, 0.2, 0.25, 0.35, 0.4}) {
      SeedPoints p{x, {}};
      for (int s = 0; s < 3; ++s) {
        const double m = 20 + 20 * x + pile(rng);
        double sum = 0, sum2 = 0;
        for (int f = 0; f < 8; ++f) {
          const double a = m + flank(rng);
          sum += a, sum2 += a * a;
        }
        p.y.push_back(sum / 8);
        spreads.push_back(std::sqrt((sum2 - sum * sum / 8) / 7));
      }
      evs.push_back(p);
    }
    const double m = 20 + 20 * truth + pile(rng), left = m + flank(rng), right = m + flank(rng);
    const double photo = 0.5 * (left + right), own = 0.5 * std::fabs(left - right);
    const PhotoError pe = photo_error(spreads, 4, own);
    const double pooled = photo_view_error(spreads, 4);
    s_m += pooled / trials;
    used_own += !pe.pooled;
    EXPECT_EQ(pe.pooled ? pe.sd : pooled, pooled);
    const RootFit r = fit_root(evs, photo, pe.sd, 0.95, -1.0, 2.0, 1, pe.dof);
    const RootFit o = fit_root(evs, photo, own, 0.95, -1.0, 2.0, 1);
    ASSERT_TRUE(r.ok && o.ok);
    covered += r.lo <= truth && truth <= r.hi;
    covered_own += o.lo <= truth && truth <= o.hi;
    width += (r.hi - r.lo) / trials, width_own += (o.hi - o.lo) / trials;
  }
  const double c = static_cast<double>(covered) / trials, co = static_cast<double>(covered_own) / trials;
  std::printf(
      "VERIFY | root fit, lab = one photograph (2 of 8 flanks) | coverage %.3f with the pooled view spread (mean s_m "
      "%.3f deg, expected %.3f), %.3f with the photograph's own; mean widths %.3f / %.3f | 0.935-0.965\n",
      c, s_m, 3.0 * std::sqrt(0.375), co, width, width_own);
  EXPECT_NEAR(s_m, 3.0 * std::sqrt(0.375), 0.05);
  EXPECT_LT(used_own, 0.03 * trials);  // the F test's 1 % of photographs whose flanks differ by chance
  EXPECT_GT(c, 0.935);
  EXPECT_LT(c, 0.965);
  EXPECT_LT(co, 0.925);
}

TEST(RealisationSpread, APhotographWhoseFlanksDifferBeyondThePilesKeepsItsOwnSpread) {
  // the committed lab photograph: flanks 27.26 and 40.95 deg against piles of flank sd 2.47 deg
  const std::vector<double> piles(14, 2.47);
  const PhotoError odd = photo_error(piles, 4, 6.85);
  EXPECT_FALSE(odd.pooled);
  EXPECT_EQ(odd.sd, 6.85);
  EXPECT_EQ(odd.dof, 1.0);
  EXPECT_GT(odd.F, odd.F99);
  const PhotoError usual = photo_error(piles, 4, 1.5);
  EXPECT_TRUE(usual.pooled);
  EXPECT_NEAR(usual.sd, 2.47 * std::sqrt(0.375), 1e-12);
  EXPECT_EQ(usual.dof, 14.0 * 7);
  const PhotoError none = photo_error({}, 4, 1.5);
  EXPECT_FALSE(none.pooled);
  EXPECT_EQ(none.sd, 1.5);
  EXPECT_EQ(none.dof, 0.0);
}

TEST(RealisationSpread, APhotographsViewSpreadIsNaNWithoutAnyPilesFlankSpread) {
  EXPECT_TRUE(std::isnan(photo_view_error({}, 4)));
  EXPECT_TRUE(std::isnan(photo_view_error({std::nan("")}, 4)));
  EXPECT_NEAR(photo_view_error({2.0, 2.0}, 4), 2.0 * std::sqrt(0.375), 1e-15);
  EXPECT_NEAR(photo_view_error({1.0, 3.0}, 1), 0.0, 1e-15);  // one view: the photograph sees what the candidates do
}
