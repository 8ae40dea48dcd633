// SPDX-License-Identifier: GPL-3.0-or-later
// The per-realisation numbers of the paper's findings from a realisation's series
// (engine/case_measures.hpp), on series whose answers are known by construction; the zone share of
// strong contacts (measure/contact_stats.hpp); and an ensemble's later realisations starting their
// packing fit where the first one ended (engine/case_ensemble.hpp, with_reused_fit).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/case_ensemble.hpp"
#include "engine/case_measures.hpp"
#include "measure/contact_stats.hpp"
#include "support/run_demcal.hpp"

using namespace demcal;
using namespace demcal::engine;

namespace {

// T_c = 0.02 s; rows every T = 0.05 from 0 to 2: z/D_t = T (to 1, then 1), strong % = 10 + 4 T
// before T = 0.3 and 11.2 - 2 (T - 0.3) after (peak 11.2 at T = 0.3, 9.8 at T = 1); the gate zone
// holds 6 %, its shoulders 12 %.
SinkholeOutputs synthetic() {
  SinkholeOutputs r;
  r.dir = "synthetic";
  r.summary.insert("critical_time_s", 0.02);
  r.summary.insert("stage2_s", 0.01);
  r.columns = {"t_s", "z_whole_over_Dt", "strong_percent", "strong_percent_gate_zone", "strong_percent_shoulders"};
  for (int q = 0; q <= 40; ++q) {
    const double T = 0.05 * q;
    const double s = T <= 0.3 ? 10 + 4 * T : 11.2 - 2 * (T - 0.3);
    r.rows.push_back({0.02 * T, std::min(T, 1.0), s, 6.0, 12.0});
  }
  return r;
}

}  // namespace

TEST(CaseMeasures, TheRiseOfALinearSeriesTakesItsWindowAndFitsItsLine) {
  const SinkholeOutputs r = synthetic();
  EXPECT_NEAR(series_measure(r, "rise_T"), 0.8, 1e-12);  // from z/D_t = 0.1 to 0.9
  EXPECT_NEAR(series_measure(r, "rise_R2"), 1.0, 1e-12);
  EXPECT_NEAR(first_crossing({0, 1, 2}, {0, 0.5, 1.0}, 0.75), 1.5, 1e-15);
  EXPECT_TRUE(std::isnan(first_crossing({0, 1}, {0, 0.5}, 0.75)));
}

TEST(CaseMeasures, TheStrongContactPeakDropSlopeAndArchAreThoseOfTheSeries) {
  const SinkholeOutputs r = synthetic();
  EXPECT_NEAR(series_measure(r, "strong_peak_T"), 0.3, 1e-12);
  EXPECT_NEAR(series_measure(r, "strong_peak_drop_pp"), 11.2 - 9.8, 1e-9);
  // least squares over 0 <= T <= 1 of the tent: negative (it falls over 0.7 of the unit, rises over 0.3)
  EXPECT_LT(series_measure(r, "strong_slope_pp"), 0.0);
  EXPECT_NEAR(series_measure(r, "arch_ratio_stage2"), 0.5, 1e-12);  // 6 % inside over 12 % at the shoulders
  SinkholeOutputs old = r;  // a series of a build before the zones: no arch, the rest unchanged
  old.columns.resize(3);
  for (auto& row : old.rows) row.resize(3);
  EXPECT_TRUE(std::isnan(series_measure(old, "arch_ratio_stage2")));
  EXPECT_NEAR(series_measure(old, "rise_T"), 0.8, 1e-12);
}

TEST(CaseMeasures, AZoneCountsItsOwnContactsAgainstTheDomainsMeanForce) {
  measure::ZoneShare z;
  EXPECT_TRUE(std::isnan(z.fraction()));
  for (double f : {1.0, 2.5, 3.0, 0.5}) z.add(f, 1.0);  // domain mean 1 N: strong above 2 N
  EXPECT_EQ(z.contacts, 4u);
  EXPECT_EQ(z.strong, 2u);
  EXPECT_DOUBLE_EQ(z.fraction(), 0.5);
}

TEST(CaseMeasures, ALaterRealisationStartsItsFitAtTheFirstOnesFittedValue) {
  const auto dir = demcal::testing::fresh_dir("demcal_reuse_fit");
  SinkholeCase c;
  c.fit.push_back({{"prep_friction", 0.0, 0.8, 0.45}, {"prep_rolling_friction"}});
  EXPECT_DOUBLE_EQ(with_reused_fit(c, (dir / "seed_1").string()).fit[0].range.initial, 0.45);  // not run yet
  std::filesystem::create_directories(dir / "seed_1");
  std::ofstream(dir / "seed_1" / "summary.toml") << "fitted_prep_friction = 0.4298\n";
  EXPECT_DOUBLE_EQ(with_reused_fit(c, (dir / "seed_1").string()).fit[0].range.initial, 0.4298);
  c.reuse_fit = false;
  EXPECT_DOUBLE_EQ(with_reused_fit(c, (dir / "seed_1").string()).fit[0].range.initial, 0.45);
  c.reuse_fit = true;
  std::ofstream(dir / "seed_1" / "summary.toml") << "fitted_prep_friction = 0.95\n";  // outside the range
  EXPECT_DOUBLE_EQ(with_reused_fit(c, (dir / "seed_1").string()).fit[0].range.initial, 0.45);
}
