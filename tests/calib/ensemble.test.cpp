// SPDX-License-Identifier: GPL-3.0-or-later
// The ensemble statistics of a study point (calib/ensemble.hpp) against values computed by hand,
// the adaptive precision rule, the band of time series on a common grid, and the one reader of
// realisations (io/realisations_reader.hpp).
#include "calib/ensemble.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "io/realisations_reader.hpp"

using namespace demcal;
using namespace demcal::calib;

// {1, 2, 3, 4}: mean 2.5, s = sqrt(5/3) = 1.2909944, se = s / 2 = 0.6454972, t_{0.975,3} = 3.1824463,
// so the 95 % interval is 2.5 -+ 2.0542603. A NaN (a realisation that did not measure it) is left out.
TEST(Ensemble, TheEstimateOfFourValuesIsTheHandComputedOne) {
  const Estimate e = estimate({1, 2, NAN, 3, 4});
  EXPECT_EQ(e.n, 4);
  EXPECT_EQ(e.missing, 1);
  EXPECT_DOUBLE_EQ(e.mean, 2.5);
  EXPECT_NEAR(e.sd, 1.2909944487, 1e-9);
  EXPECT_NEAR(e.standard_error, 0.6454972244, 1e-9);
  EXPECT_NEAR(e.lo, 2.5 - 2.0542603, 1e-6);
  EXPECT_NEAR(e.hi, 2.5 + 2.0542603, 1e-6);
  EXPECT_NEAR(e.relative_half_width(), 2.0542603 / 2.5, 1e-6);
  const Estimate one = estimate({7.0});  // one realisation: a mean, no interval
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.mean, 7.0);
  EXPECT_TRUE(std::isnan(one.lo) && std::isnan(one.hi) && std::isnan(one.standard_error));
  EXPECT_TRUE(std::isnan(estimate({}).mean));
}

// a = {9, 11, 10} (mean 10, se 1/sqrt 3), b = {4, 6, 5} (mean 5, se 1/sqrt 3): r = 2, se_r =
// 2 sqrt((0.0577)^2 + (0.1155)^2) = 0.2582, t_{0.975,2} = 4.302653.
TEST(Ensemble, TheRatioOfTwoMeansHasTheDeltaMethodInterval) {
  const Estimate r = ratio(estimate({9, 11, 10}), estimate({4, 6, 5}));
  EXPECT_DOUBLE_EQ(r.mean, 2.0);
  EXPECT_EQ(r.n, 3);
  EXPECT_NEAR(r.standard_error, 2 * std::sqrt(1.0 / 300 + 1.0 / 75), 1e-12);
  EXPECT_NEAR(r.lo, 2 - 4.302653 * 0.2581989, 1e-5);
  EXPECT_NEAR(r.hi, 2 + 4.302653 * 0.2581989, 1e-5);
  EXPECT_TRUE(std::isnan(ratio(estimate({1.0}), estimate({4, 6, 5})).lo));
}

// Tight values stop the run once min_realisations have run; wide values run to the cap; a
// realisation without the measurement counts toward the cap only.
TEST(Ensemble, ThePrecisionRuleStopsWhenTheIntervalIsReachedAndAtTheCapOtherwise) {
  const PrecisionRule rule{"critical_time_s", 0.10, 3, 5};
  EXPECT_EQ(precision_state({10.0, 10.1}, rule), PrecisionState::More);  // below min_realisations
  // {10, 10.1, 9.9}: s = 0.1, half-width 4.3027 * 0.0577 = 0.248, 2.5 % of the mean
  EXPECT_EQ(precision_state({10.0, 10.1, 9.9}, rule), PrecisionState::Reached);
  // {5, 15, 10}: s = 5, half-width 12.4: more than 100 % of the mean
  EXPECT_EQ(precision_state({5.0, 15.0, 10.0}, rule), PrecisionState::More);
  EXPECT_EQ(precision_state({5.0, 15.0, 10.0, 6.0}, rule), PrecisionState::More);
  EXPECT_EQ(precision_state({5.0, 15.0, 10.0, 6.0, 14.0}, rule), PrecisionState::Capped);
  // a NaN: 3 run, 2 measured: tight, but n = 2 has t = 12.7 -> 12.7 * 0.05 / 10.05 = 6.3 %: reached
  EXPECT_EQ(precision_state({10.0, NAN, 10.1}, rule), PrecisionState::Reached);
  EXPECT_EQ(precision_state({NAN, NAN, 10.0, NAN, NAN}, rule), PrecisionState::Capped);
  // the rule's boundary: {9, 11, 10} has half-width 4.3027 * 1 / sqrt(3) = 2.484 = 24.8 % of 10
  EXPECT_EQ(precision_state({9.0, 11.0, 10.0}, {"x", 0.249, 3, 5}), PrecisionState::Reached);
  EXPECT_EQ(precision_state({9.0, 11.0, 10.0}, {"x", 0.248, 3, 5}), PrecisionState::More);
}

// The dense D_t/B = 2 box's first 7 T_c (ms; mean 89.70, sd 13.02): the half-width
// t_{0.975, n-1} 13.02 / sqrt(n) is 10.4 % of the mean at n = 10 and 9.75 % at n = 11, so the rule
// will probably need 11; a cap below that is the answer; a rule already reached or capped needs no more.
TEST(Ensemble, ThePredictedNumberOfRealisationsIsTheFirstWhoseIntervalWouldMeetTheRule) {
  const std::vector<double> v{86.0794, 78.5648, 109.36, 79.1649, 82.8605, 107.296, 84.5689};
  EXPECT_EQ(predicted_realisations(v, {"critical_time_s", 0.10, 5, 12}), 11u);
  EXPECT_EQ(predicted_realisations(v, {"critical_time_s", 0.10, 5, 9}), 9u);
  EXPECT_EQ(predicted_realisations(v, {"critical_time_s", 0.104, 5, 12}), 10u);  // 10.38 % at n = 10
  EXPECT_EQ(predicted_realisations(v, {"critical_time_s", 0.20, 5, 12}), 7u);    // reached: none more
  EXPECT_EQ(predicted_realisations(v, {"critical_time_s", 0.10, 5, 7}), 7u);     // capped: none more
  // below the minimum: the minimum; a missing value counts toward the cap, not the interval (one more)
  EXPECT_EQ(predicted_realisations({10.0, 10.1}, {"x", 0.10, 5, 12}), 5u);
  const PrecisionRule fine{"x", 0.001, 3, 400};
  const std::size_t without = predicted_realisations({10.0, 10.1, 9.9, 10.0}, fine);
  EXPECT_GT(without, 200u);  // s = 0.0816: about (1.97 * 8.16)^2 = 259 at +-0.1 %
  EXPECT_LT(without, 400u);
  EXPECT_EQ(predicted_realisations({10.0, NAN, 10.1, 9.9, 10.0}, fine), without + 1);
}

// Two realisations, one that stops early: the band holds both where both span the grid point, one
// where only one does, none beyond.
TEST(Ensemble, TimeSeriesAreAveragedOnACommonGridWithTheirBand) {
  const Band b = band_on_grid({{0, 1, 2, 3}, {0, 2}}, {{0, 1, 2, 3}, {0, 4}}, {0.0, 1.0, 2.0, 2.5, 4.0});
  ASSERT_EQ(b.x.size(), 5u);
  EXPECT_EQ(b.n[0], 2);
  EXPECT_DOUBLE_EQ(b.mean[1], 1.5);  // 1 and the interpolated 2
  EXPECT_DOUBLE_EQ(b.mean[2], 3.0);  // 2 and 4: s = sqrt(2), se = 1, t_{0.975,1} = 12.7062
  EXPECT_NEAR(b.lo[2], 3.0 - 12.7062047, 1e-6);
  EXPECT_NEAR(b.hi[2], 3.0 + 12.7062047, 1e-6);
  EXPECT_EQ(b.n[3], 1);
  EXPECT_DOUBLE_EQ(b.mean[3], 2.5);
  EXPECT_TRUE(std::isnan(b.lo[3]));
  EXPECT_EQ(b.n[4], 0);
  EXPECT_TRUE(std::isnan(b.mean[4]));
  const auto g = uniform_grid(0.0, 2.0, 5);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_DOUBLE_EQ(g[1], 0.5);
  EXPECT_DOUBLE_EQ(g[4], 2.0);
}

namespace {
Realisations read(const std::string& text) {
  const toml::table t = io::parse_toml(text, "case.toml");
  io::Reader r(t, "case.toml [evaluation]");
  Realisations d;
  d.seeds = {42};
  Realisations out = io::read_realisations(r, d, 42, {"critical_time_s", "void_ratio_core"});
  r.finish();
  return out;
}
std::string error_of(const std::string& text) {
  try {
    read(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Ensemble, TheRealisationsAreReadOnceInEveryForm) {
  EXPECT_EQ(read("").seeds, (std::vector<std::uint64_t>{42}));
  EXPECT_EQ(read("seeds = [3, 9]").seeds, (std::vector<std::uint64_t>{3, 9}));
  EXPECT_EQ(read("realisations = 3").seeds, (std::vector<std::uint64_t>{42, 43, 44}));
  const Realisations p =
      read("precision = { measurement = \"critical_time_s\", relative_ci95 = 0.1, min_realisations = 5 }");
  ASSERT_TRUE(p.precision.has_value());
  EXPECT_EQ(p.precision->min_realisations, 5);
  EXPECT_EQ(p.precision->max_realisations, 12);
  EXPECT_EQ(p.seeds.size(), 12u);
  EXPECT_EQ(p.first_batch(), 5u);
  EXPECT_NE(error_of("precision = { measurement = \"T_c\" }").find("known: critical_time_s, void_ratio_core"),
            std::string::npos);
  EXPECT_NE(error_of("seeds = [1]\nrealisations = 2").find("not several"), std::string::npos);
  EXPECT_NE(error_of("seeds = [1, 1]").find("seeds must differ"), std::string::npos);
  EXPECT_NE(error_of("realisations = 0").find("'realisations'"), std::string::npos);
  EXPECT_NE(error_of("precision = { measurement = \"critical_time_s\", min_realisations = 6, max_realisations = 5 }")
                .find("max_realisations"),
            std::string::npos);
  EXPECT_NE(
      error_of("precision = { measurement = \"critical_time_s\", relative = 0.1 }").find("unknown key 'relative'"),
      std::string::npos);
}
