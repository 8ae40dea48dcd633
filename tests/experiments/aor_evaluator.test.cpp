// SPDX-License-Identifier: GPL-3.0-or-later
// Multi-seed evaluation and packing re-use on the tiny cylinder: a re-used packing gives exactly
// the result of a fresh one (so re-use changes nothing but the cost), a packing made with other
// inputs is never re-used, and each seed is its own packing.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.hpp"
#include "experiments/lifting_cylinder/aor_evaluator.hpp"
#include "support/tiny_cylinder.hpp"

using namespace demcal;
using namespace demcal::experiments;

namespace {

LiftingCylinderSpec tiny() {
  LiftingCylinderSpec s = demcal::testing::tiny_cylinder();
  s.prep_friction = 0.4;
  s.prep_rolling_friction = 0.3;
  return s;
}

}  // namespace

TEST(AorEvaluator, ReusedPackingGivesTheFreshResultAndOtherInputsAreNotReused) {
  const auto dir = (std::filesystem::temp_directory_path() / "demcal_packing_reuse").string();
  std::filesystem::remove_all(dir);
  AorEvaluatorSettings cached;
  cached.seeds = {1};
  cached.packing_dir = dir;
  AorEvaluatorSettings fresh = cached;
  fresh.packing_dir.clear();

  LiftingCylinderSpec a = tiny(), b = tiny();
  a.rolling_friction = 0.1;
  b.rolling_friction = 0.5;  // another candidate: same packing inputs
  const auto first = AorEvaluator(cached).evaluate(a);
  ASSERT_FALSE(first[0].failed) << first[0].message;
  EXPECT_FALSE(first[0].packing_reused);
  const auto second = AorEvaluator(cached).evaluate(b);
  EXPECT_TRUE(second[0].packing_reused);
  const auto reference = AorEvaluator(fresh).evaluate(b);
  EXPECT_FALSE(reference[0].packing_reused);
  EXPECT_EQ(second[0].aor_deg, reference[0].aor_deg);  // bit for bit
  EXPECT_EQ(second[0].result.particles, reference[0].result.particles);
  EXPECT_GT(second[0].aor_deg, first[0].aor_deg);  // mu_r 0.5 piles steeper than 0.1

  LiftingCylinderSpec other = b;
  other.prep_friction = 0.6;  // another preparation: a new packing, not the saved one
  const auto third = AorEvaluator(cached).evaluate(other);
  EXPECT_FALSE(third[0].packing_reused);
  std::filesystem::remove_all(dir);
}

TEST(AorEvaluator, BadSettingsAndEstimatorNames) {
  AorEvaluatorSettings s;
  s.seeds.clear();
  EXPECT_THROW(AorEvaluator{s}, InputError);
  s.seeds = {1};
  s.threads_per_run = 0;
  EXPECT_THROW(AorEvaluator{s}, InputError);
  EXPECT_EQ(parse_estimator("cone"), AorEstimator::Cone);
  try {
    parse_estimator("photo");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("known: profile, cone, silhouette"), std::string::npos);
  }
}
