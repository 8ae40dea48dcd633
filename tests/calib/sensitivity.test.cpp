// SPDX-License-Identifier: GPL-3.0-or-later
// Sensitivity designs and estimators against analytic values: the Ishigami function (Ishigami &
// Homma 1990, a = 7, b = 0.1; indices from Sobol' & Levitan 1999 / Saltelli et al. 2008 sec. 4.5)
// and a linear model, whose Sobol indices are c_i^2 / sum c^2 and whose Morris effects are exactly
// c_i (range) with sigma = 0.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "calib/sensitivity.hpp"
#include "core/error.hpp"

using namespace demcal::calib;

namespace {

double ishigami(const std::vector<double>& u) {
  const double pi = std::numbers::pi;
  const double x1 = -pi + 2 * pi * u[0], x2 = -pi + 2 * pi * u[1], x3 = -pi + 2 * pi * u[2];
  return std::sin(x1) + 7.0 * std::sin(x2) * std::sin(x2) + 0.1 * std::pow(x3, 4) * std::sin(x1);
}

// Analytic: V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2; V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8,
// V13 = b^2 pi^8 (1/18 - 1/50), V3 = 0.
struct IshigamiTruth {
  double S[3], ST[3];
  IshigamiTruth() {
    const double a = 7, b = 0.1, pi = std::numbers::pi;
    const double V = a * a / 8 + b * std::pow(pi, 4) / 5 + b * b * std::pow(pi, 8) / 18 + 0.5;
    const double V1 = 0.5 * std::pow(1 + b * std::pow(pi, 4) / 5, 2), V2 = a * a / 8;
    const double V13 = b * b * std::pow(pi, 8) * (1.0 / 18 - 1.0 / 50);
    S[0] = V1 / V, S[1] = V2 / V, S[2] = 0;
    ST[0] = (V1 + V13) / V, ST[1] = V2 / V, ST[2] = V13 / V;
  }
};

}  // namespace

TEST(Sobol, IshigamiIndicesWithinHalfAHundredthAtN8192) {
  const IshigamiTruth t;
  EXPECT_NEAR(t.S[0], 0.3139, 1e-4);  // the published values
  EXPECT_NEAR(t.ST[2], 0.2437, 1e-4);
  const SaltelliDesign d = saltelli_design(3, 8192);
  ASSERT_EQ(d.unit.size(), 8192u * 5);
  std::vector<double> y;
  for (const auto& u : d.unit) y.push_back(ishigami(u));
  const SobolResult r = sobol_indices(d, y, 200, 0.95, 3);
  for (int i = 0; i < 3; ++i) {
    std::printf("  Ishigami x%d: S %.4f (analytic %.4f, 95%% CI %.4f..%.4f)  ST %.4f (analytic %.4f)\n", i + 1,
                r.indices[i].first, t.S[i], r.indices[i].first_ci.lo, r.indices[i].first_ci.hi, r.indices[i].total,
                t.ST[i]);
    EXPECT_NEAR(r.indices[i].first, t.S[i], 0.005) << "S" << i + 1;
    EXPECT_NEAR(r.indices[i].total, t.ST[i], 0.005) << "ST" << i + 1;
    EXPECT_LE(r.indices[i].first_ci.lo, r.indices[i].first);
    EXPECT_GE(r.indices[i].first_ci.hi, r.indices[i].first);
    EXPECT_LT(r.indices[i].total_ci.hi - r.indices[i].total_ci.lo, 0.1);
  }
  EXPECT_EQ(r.rows_used, 8192u);
}

TEST(Sobol, LinearModelIndicesAreSquaredCoefficientShares) {
  const double c[3] = {1.0, 2.0, 0.5};
  const double sum = 1 + 4 + 0.25;
  const SobolResult r =
      sobol_of_function(3, 4096, [&](const std::vector<double>& u) { return c[0] * u[0] + c[1] * u[1] + c[2] * u[2]; });
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.indices[i].first, c[i] * c[i] / sum, 0.01);
    EXPECT_NEAR(r.indices[i].total, c[i] * c[i] / sum, 0.01);
  }
}

TEST(Sobol, FailedPointsDropTheirRowsOnly) {
  const SaltelliDesign d = saltelli_design(2, 64);
  std::vector<double> y;
  for (const auto& u : d.unit) y.push_back(u[0] + u[1]);
  y[3] = NAN;            // row 3 of A
  y[2 * 64 + 10] = NAN;  // row 10 of AB_1
  const SobolResult r = sobol_indices(d, y, 0, 0.95, 1);
  EXPECT_EQ(r.rows_used, 62u);
  EXPECT_TRUE(std::isfinite(r.indices[0].first));
}

TEST(Morris, LinearModelEffectsAreExactCoefficientsWithZeroSpread) {
  const std::vector<double> c = {3.0, -1.5, 0.0, 0.25};
  const MorrisDesign d = morris_design(4, 10, 4, 42);
  ASSERT_EQ(d.unit.size(), 50u);
  EXPECT_NEAR(d.delta, 2.0 / 3.0, 1e-15);
  std::vector<double> y;
  for (const auto& u : d.unit) {
    double v = 0;
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(u[i], 0.0);
      EXPECT_LE(u[i], 1.0);
      v += c[i] * u[i];
    }
    y.push_back(v);
  }
  const auto m = morris_indices(d, 4, y, 100, 0.95, 7);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(m[i].mu, c[i], 1e-12);
    EXPECT_NEAR(m[i].mu_star, std::fabs(c[i]), 1e-12);
    EXPECT_NEAR(m[i].sigma, 0.0, 1e-12);
    EXPECT_EQ(m[i].effects, 10);
  }
}

TEST(Morris, InteractionShowsAsSpreadAndIshigamiRanksX3AboveZeroFirstOrder) {
  // y = u0 * u1: each effect depends on the other parameter, so sigma > 0; u2 has no effect
  const MorrisDesign d = morris_design(3, 20, 4, 5);
  std::vector<double> y;
  for (const auto& u : d.unit) y.push_back(u[0] * u[1]);
  const auto m = morris_indices(d, 3, y, 0, 0.95, 1);
  EXPECT_GT(m[0].sigma, 0.1);
  EXPECT_GT(m[1].sigma, 0.1);
  EXPECT_EQ(m[2].mu_star, 0.0);
  // Ishigami: x3 acts only through its interaction with x1 (S3 = 0, ST3 = 0.24): Morris sees it
  const MorrisDesign di = morris_design(3, 50, 4, 9);
  std::vector<double> yi;
  for (const auto& u : di.unit) yi.push_back(ishigami(u));
  const auto mi = morris_indices(di, 3, yi, 0, 0.95, 1);
  EXPECT_GT(mi[2].mu_star, 1.0);
  EXPECT_GT(mi[2].sigma, 1.0);
}

TEST(Morris, BadDesignInputsAreRefusedWithTheReason) {
  EXPECT_THROW(morris_design(3, 1, 4, 1), demcal::InputError);
  EXPECT_THROW(morris_design(3, 4, 3, 1), demcal::InputError);
  EXPECT_THROW(saltelli_design(21, 8), demcal::InputError);
  EXPECT_THROW(validate({{"youngs_modulus", 0.0, 1e9, true}}), demcal::InputError);
}

TEST(ResponseSurface, RecoversAQuadraticExactlyAndItsSobolIndices) {
  // y = 1 + 2 u0 - u1 + 3 u0 u1 + 0.5 u2^2 on a Morris design (4 levels: quadratics identifiable)
  const MorrisDesign d = morris_design(3, 8, 4, 11);
  const auto f = [](const std::vector<double>& u) { return 1 + 2 * u[0] - u[1] + 3 * u[0] * u[1] + 0.5 * u[2] * u[2]; };
  std::vector<double> y;
  for (const auto& u : d.unit) y.push_back(f(u));
  const QuadraticSurface s = fit_quadratic(d.unit, y);
  EXPECT_LT(s.loo_rmse, 1e-10);
  EXPECT_NEAR(s.q2, 1.0, 1e-10);
  EXPECT_NEAR(s({0.3, 0.7, 0.2}), f({0.3, 0.7, 0.2}), 1e-10);
  const SobolResult a = sobol_of_function(3, 8192, s), b = sobol_of_function(3, 8192, f);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a.indices[i].first, b.indices[i].first, 1e-8);
  // on a noisy response, the leave-one-out error is about the noise
  std::vector<double> yn = y;
  for (std::size_t i = 0; i < yn.size(); ++i) yn[i] += 0.1 * std::sin(12.9898 * static_cast<double>(i) * 78.233);
  const QuadraticSurface sn = fit_quadratic(d.unit, yn);
  EXPECT_GT(sn.loo_rmse, sn.fit_rmse);
  EXPECT_LT(sn.loo_rmse, 0.3);
  EXPECT_THROW(fit_quadratic({{0.1, 0.2, 0.3}}, {1.0}), demcal::InputError);
}

TEST(SensitivityParameter, LogMappingIsGeometric) {
  const SensitivityParameter p{"E", 1e8, 1e9, true};
  EXPECT_NEAR(p.from_unit(0.5), std::sqrt(1e17), 1e-3);
  EXPECT_NEAR(p.to_unit(p.from_unit(0.3)), 0.3, 1e-12);
  const SensitivityParameter q{"mu", 0.2, 0.6, false};
  EXPECT_NEAR(q.from_unit(0.25), 0.3, 1e-15);
}

// Issue 25: Morris on a noisy analytic function, y_s(u) = 10 u_1 + 0 u_2 + 2 u_3 + N(0, 1) per seed
// (4 seeds per point, 10 trajectories): u_1 and u_3 stand out of the replicate noise, the
// zero-effect u_2 does not. Over 400 designs with fresh noise, u_2 is called distinguishable at
// about the nominal 5 % (between 1 and 10 %), u_1 every time.
TEST(Morris, AZeroEffectInputIsIndistinguishableFromTheReplicateNoise) {
  int false_calls = 0, true_calls = 0, designs = 400;
  for (int rep = 0; rep < designs; ++rep) {
    const MorrisDesign d = morris_design(3, 10, 4, 100 + rep);
    gsl_rng* r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 7 + rep);
    std::vector<double> y;
    std::vector<std::vector<double>> per_seed;
    for (const auto& u : d.unit) {
      per_seed.emplace_back();
      double mean = 0;
      for (int s = 0; s < 4; ++s)
        per_seed.back().push_back(10 * u[0] + 2 * u[2] + gsl_ran_ugaussian(r)), mean += per_seed.back().back() / 4;
      y.push_back(mean);
    }
    gsl_rng_free(r);
    const auto m = morris_indices(d, 3, y, 0, 0.95, 1);
    const auto n = morris_noise(d, 3, per_seed, m, 0.95, 3 + rep, 4000);
    ASSERT_EQ(n.size(), 3u);
    if (rep == 0) {
      EXPECT_TRUE(n[0].distinguishable) << m[0].mu_star << " vs " << n[0].noise_threshold;
      EXPECT_TRUE(n[2].distinguishable) << m[2].mu_star << " vs " << n[2].noise_threshold;
      EXPECT_FALSE(n[1].distinguishable) << m[1].mu_star << " vs " << n[1].noise_threshold;
      // the expected mu* of noise alone: sqrt(2/pi) sqrt(2) / (Delta sqrt(4)), Delta = 2/3
      EXPECT_NEAR(n[1].noise_mu_star, std::sqrt(2 / M_PI) * std::sqrt(2.0) / (2.0 / 3 * 2), 0.25);
      EXPECT_EQ(n[1].effects, 10);
    }
    false_calls += n[1].distinguishable;
    true_calls += n[0].distinguishable;
  }
  const double rate = static_cast<double>(false_calls) / designs;
  std::printf(
      "VERIFY | Morris replicate noise | zero-effect input called distinguishable in %.3f of %d designs "
      "(nominal 0.05) | [0.01, 0.10]\n",
      rate, designs);
  EXPECT_GE(rate, 0.01);
  EXPECT_LE(rate, 0.10);
  EXPECT_EQ(true_calls, designs);
}

// Two points of two seeds each, {1, 3} and {2, 2}, one of three seeds {0, 1, 2}, and one of one
// seed (no noise estimate): se^2 = 2/2, 0, 1/3, so the floor is mean(1, 0, 1/3) / V with V = 4.
TEST(Sobol, TheNoiseFloorIsTheMeanSquaredStandardErrorOverTheVariance) {
  EXPECT_NEAR(sobol_noise_floor({{1, 3}, {2, 2}, {0, 1, 2}, {5}}, 4.0), (1.0 + 0.0 + 1.0 / 3) / 3 / 4, 1e-15);
  EXPECT_TRUE(std::isnan(sobol_noise_floor({{1}, {2}}, 1.0)));
}
