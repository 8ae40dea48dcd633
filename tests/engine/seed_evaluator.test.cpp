// SPDX-License-Identifier: GPL-3.0-or-later
// The one multi-seed evaluator and its packing store (engine/evaluator.hpp) on the tiny
// cylinder: a re-used packing gives exactly the result of a fresh one (so re-use changes nothing
// but the cost), a packing made with other inputs is never re-used, and each seed is its own
// packing. (These were the tests of AorEvaluator, the lifting cylinder's own view of it, now gone.)
#include <gtest/gtest.h>

#include <any>
#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "engine/evaluator.hpp"
#include "io/checkpoint.hpp"
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"
#include "engine/study_config.hpp"
#include "support/tiny_cylinder.hpp"

using namespace demcal;
using namespace demcal::experiments;
using namespace demcal::engine;

namespace {

LiftingCylinderSpec tiny() {
  LiftingCylinderSpec s = demcal::testing::tiny_cylinder();
  s.prep_friction = 0.4;
  s.prep_rolling_friction = 0.3;
  return s;
}

SeedRun first_run(const SeedEvaluatorSettings& s, const LiftingCylinderSpec& spec) {
  return SeedEvaluator(s).evaluate(LiftingCylinderExperiment(spec)).front();
}

double angle(const SeedRun& r) { return r.measurements.scalar("aor_silhouette_deg"); }

}  // namespace

TEST(SeedEvaluator, ReusedPackingGivesTheFreshResultAndOtherInputsAreNotReused) {
  const auto dir = (std::filesystem::temp_directory_path() / "demcal_packing_reuse").string();
  std::filesystem::remove_all(dir);
  SeedEvaluatorSettings cached;
  cached.seeds = {1};
  cached.packing_dir = dir;
  SeedEvaluatorSettings fresh = cached;
  fresh.packing_dir.clear();

  LiftingCylinderSpec a = tiny(), b = tiny();
  a.rolling_friction = 0.1;
  b.rolling_friction = 0.5;  // another candidate: same packing inputs
  const SeedRun first = first_run(cached, a);
  ASSERT_FALSE(first.failed) << first.message;
  EXPECT_FALSE(first.packing_reused);
  const SeedRun second = first_run(cached, b);
  EXPECT_TRUE(second.packing_reused);
  const SeedRun reference = first_run(fresh, b);
  EXPECT_FALSE(reference.packing_reused);
  EXPECT_EQ(angle(second), angle(reference));  // bit for bit
  EXPECT_EQ(std::any_cast<LiftingCylinderResult>(second.measurements.detail).particles,
            std::any_cast<LiftingCylinderResult>(reference.measurements.detail).particles);
  EXPECT_GT(angle(second), angle(first));  // mu_r 0.5 piles steeper than 0.1
  // the evaluation of the runs: the chosen estimator's values and every measurement per seed
  Evaluation e;
  EXPECT_EQ(gather_evaluation({second}, "aor_cone_deg", e), "");
  EXPECT_EQ(e.seeds, std::vector<std::uint64_t>{1});
  EXPECT_EQ(e.values, std::vector<double>{second.measurements.scalar("aor_cone_deg")});
  EXPECT_EQ(e.measurements.at("aor_silhouette_deg"), std::vector<double>{angle(second)});

  LiftingCylinderSpec other = b;
  other.prep_friction = 0.6;  // another preparation: a new packing, not the saved one
  const SeedRun third = first_run(cached, other);
  EXPECT_FALSE(third.packing_reused);
  std::filesystem::remove_all(dir);
}

TEST(SeedEvaluator, BadSettingsAndEstimatorNames) {
  SeedEvaluatorSettings s;
  s.seeds.clear();
  EXPECT_THROW(SeedEvaluator{s}, InputError);
  s.seeds = {1};
  s.threads_per_run = 0;
  EXPECT_THROW(SeedEvaluator{s}, InputError);
  // the estimator is checked once, where the study file is read, naming the known ones
  try {
    load_study_text(std::string(demcal::testing::kTinyTestTable) + "[evaluation]\nestimator = \"photo\"\n", "s.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected silhouette, profile or cone"), std::string::npos) << e.what();
  }
}

// The one kept-packing format (issue 25: the store's and a sinkhole case's packing.h5 are read and
// written by the same code): a file keeps its key and the seconds its making took; one written
// with the key alone (the store's format before) is still re-used, with the seconds unknown.
TEST(SeedEvaluator, AKeptPackingIsReadBackOnlyUnderItsKey) {
  const auto dir = std::filesystem::temp_directory_path() / "demcal_keyed_packing";
  std::filesystem::create_directories(dir);
  SeedEvaluatorSettings one;
  one.seeds = {1};
  const World w = first_run(one, tiny()).measurements.final_state;
  const std::string a = (dir / "a.h5").string(), b = (dir / "b.h5").string();
  write_keyed_packing(a, w, "key one", "config", 12.5);
  const auto kept = read_keyed_packing(a, "key one");
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ(kept->made_seconds, 12.5);
  EXPECT_EQ(kept->world.particles.size(), w.particles.size());
  EXPECT_FALSE(read_keyed_packing(a, "key two").has_value());
  EXPECT_EQ(keyed_packing_key(a), "key one");
  io::CheckpointMeta old;
  old.extra["packing_key"] = "key one";
  io::write_checkpoint(b, w, old);
  const auto older = read_keyed_packing(b, "key one");
  ASSERT_TRUE(older.has_value());
  EXPECT_TRUE(std::isnan(older->made_seconds));
  std::filesystem::remove_all(dir);
}

// The one step of every kept packing (issue 25: the store's and a sinkhole case's packing.h5 share
// it): a file of the same key is re-used; one of other inputs, or one cut short by a killed run, is
// made again and rewritten; a failed write is an error where the packing must be kept.
TEST(SeedEvaluator, KeepPackingReusesMakesAgainAndRewrites) {
  const auto dir = std::filesystem::temp_directory_path() / "demcal_keep_packing";
  std::filesystem::remove_all(dir);
  SeedEvaluatorSettings one;
  one.seeds = {1};
  const World w = first_run(one, tiny()).measurements.final_state;
  const std::string path = (dir / "sub" / "packing.h5").string();
  int made = 0;
  const auto make = [&] {
    ++made;
    return w;
  };
  const KeptPacking first = keep_packing(path, "key one", make, "config", true);
  EXPECT_FALSE(first.reused);
  EXPECT_EQ(made, 1);
  EXPECT_TRUE(first.note.empty()) << first.note;
  EXPECT_TRUE(std::isfinite(read_keyed_packing(path, "key one")->made_seconds));
  const KeptPacking again = keep_packing(path, "key one", make);
  EXPECT_TRUE(again.reused);
  EXPECT_EQ(made, 1);
  EXPECT_EQ(again.packing.world.particles.size(), w.particles.size());
  const KeptPacking other = keep_packing(path, "key two", make);
  EXPECT_FALSE(other.reused);
  EXPECT_TRUE(other.other_inputs);
  EXPECT_EQ(made, 2);
  EXPECT_EQ(keyed_packing_key(path), "key two");
  std::filesystem::resize_file(path, 100);  // a run killed while writing it
  const KeptPacking damaged = keep_packing(path, "key two", make, "", true);
  EXPECT_FALSE(damaged.reused);
  EXPECT_EQ(made, 3);
  EXPECT_NE(damaged.note.find("unreadable"), std::string::npos) << damaged.note;
  EXPECT_TRUE(read_keyed_packing(path, "key two").has_value());
  const std::string blocked = (dir / "sub" / "packing.h5" / "x.h5").string();  // a file where a folder must be
  EXPECT_THROW(keep_packing(blocked, "k", make, "", true), std::exception);
  const KeptPacking noted = keep_packing(blocked, "k", make);
  EXPECT_NE(noted.note.find("packing"), std::string::npos);
  std::filesystem::remove_all(dir);
}
