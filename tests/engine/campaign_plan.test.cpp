// SPDX-License-Identifier: GPL-3.0-or-later
// The campaign's plan of realisations (engine/campaign_plan.hpp), read from the folders alone: which
// realisations start next, so that the slots stay busy to the end of an ensemble.
#include "engine/campaign_plan.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "engine/case_ensemble.hpp"
#include "support/run_demcal.hpp"

using namespace demcal;
using namespace demcal::engine;
using demcal::testing::fresh_dir;

namespace {
CampaignEnsemble ensemble_in(const std::filesystem::path& dir, std::uint64_t first_seed) {
  CampaignEnsemble e;
  e.part = "cases", e.name = "dense_dt2", e.dir = dir.string();
  e.c.realisations.seeds = calib::consecutive_seeds(first_seed, 12);
  e.c.realisations.precision = calib::PrecisionRule{"critical_time_s", 0.10, 5, 12};
  return e;
}
void finished(const std::filesystem::path& dir, std::uint64_t seed, double critical_time_s) {
  const auto d = dir / seed_folder(seed);
  std::filesystem::create_directories(d);
  std::ofstream(d / "summary.toml") << "seed = " << seed << "\ncritical_time_s = " << critical_time_s << "\n";
}
}  // namespace

// The dense D_t/B = 2 box's first 7 T_c: the rule will probably need 11 (calib's test of
// predicted_realisations), so seeds 8-11 are planned at once. It planned seed 8 alone, and a
// 2-slot campaign ran the tail of an ensemble on one core while the other waited.
TEST(CampaignPlan, PastTheMinimumAnEnsemblePlansAsManyAsItsRulePredictsItNeeds) {
  const auto dir = fresh_dir("campaign_plan_predicted");
  const std::vector<double> tc{0.0860794, 0.0785648, 0.10936, 0.0791649, 0.0828605, 0.107296, 0.0845689};
  for (std::size_t k = 0; k < tc.size(); ++k) finished(dir, 100 + k, tc[k]);
  const std::vector<RealisationTask> tasks = plan_round(std::vector<CampaignEnsemble>{ensemble_in(dir, 100)});
  ASSERT_EQ(tasks.size(), 4u);
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    EXPECT_EQ(tasks[k].seed, 107 + k);
    EXPECT_EQ(tasks[k].reuse_from, (dir / seed_folder(100)).string());  // the first's fit
  }
  // one that finished out of order (a killed round) is not planned again
  finished(dir, 109, 0.09);
  const std::vector<RealisationTask> again = plan_round(std::vector<CampaignEnsemble>{ensemble_in(dir, 100)});
  ASSERT_EQ(again.size(), 3u);
  EXPECT_EQ(again[0].seed, 107u);
  EXPECT_EQ(again[1].seed, 108u);
  EXPECT_EQ(again[2].seed, 110u);
}

// The first realisation alone until its packing is done (the later ones re-use its fit; they
// waited for its drainage too), then the rest of the minimum; a rule that is reached plans nothing.
TEST(CampaignPlan, TheFirstRunsAloneUntilItsPackingIsDoneThenTheMinimumAndAReachedRuleNothing) {
  const auto dir = fresh_dir("campaign_plan_minimum");
  CampaignEnsemble e = ensemble_in(dir, 1);
  PackingFitParameter prep;
  prep.range.name = "prep_friction";
  e.c.fit.push_back(prep);  // a packing fit that later realisations re-use
  ASSERT_EQ(plan_round(std::vector<CampaignEnsemble>{e}).size(), 1u);
  std::filesystem::create_directories(dir / seed_folder(1));
  std::ofstream(dir / seed_folder(1) / "packing_summary.toml") << "fitted_prep_friction = 0.02\n";
  const std::vector<RealisationTask> draining = plan_round(std::vector<CampaignEnsemble>{e});
  ASSERT_EQ(draining.size(), 5u);  // the first (draining: the scheduler skips what runs) and 2-5
  EXPECT_EQ(draining[0].seed, 1u);
  EXPECT_EQ(draining[0].reuse_from, "");
  EXPECT_EQ(draining[1].reuse_from, (dir / seed_folder(1)).string());
  finished(dir, 1, 0.100);
  const std::vector<RealisationTask> rest = plan_round(std::vector<CampaignEnsemble>{e});
  ASSERT_EQ(rest.size(), 4u);
  EXPECT_EQ(rest.back().seed, 5u);
  for (std::uint64_t s = 2; s <= 5; ++s) finished(dir, s, 0.100 + 0.001 * static_cast<double>(s));
  EXPECT_TRUE(plan_round(std::vector<CampaignEnsemble>{e}).empty());
  EXPECT_TRUE(progress_of(e).complete);
}
