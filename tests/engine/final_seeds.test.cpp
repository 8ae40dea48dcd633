// SPDX-License-Identifier: GPL-3.0-or-later
// The seeds of a one-parameter stage's final evaluations (engine/study_config.hpp): they
// continue the study's own list. Issue 30 item 16: with [evaluation] seeds = [11, 12] the final
// evaluations added seeds 1-6, the default job's own, so an "independent" repeat shared 6 of its 14
// seed points with the default run.
#include <gtest/gtest.h>

#include "engine/study_config.hpp"

using demcal::engine::final_seed_list;
using demcal::engine::more_seeds;
using demcal::engine::StudyConfig;

TEST(FinalSeeds, ContinueTheStudysOwnListAndNeverTakeAnotherStudysLowNumbers) {
  StudyConfig c;
  c.seeds = {11, 12};
  c.final_seeds = 4;
  EXPECT_EQ(final_seed_list(c), (std::vector<std::uint64_t>{11, 12, 13, 14}));
  // the final point has 11-14; two more seeds there: 15, 16 (before: 1, 2)
  EXPECT_EQ(more_seeds(c, {11, 12, 13, 14}, 2), (std::vector<std::uint64_t>{15, 16}));
  // a new value with the study's seeds only lacks 13, 14 first
  EXPECT_EQ(more_seeds(c, {11, 12}, 3), (std::vector<std::uint64_t>{13, 14, 15}));
}

TEST(FinalSeeds, TheDefaultJobsSeedsAreUnchanged) {
  StudyConfig c;  // [evaluation] seeds = [1, 2], final_seeds = 4: 1-4, then 5, 6 (the committed run)
  c.seeds = {1, 2};
  c.final_seeds = 4;
  EXPECT_EQ(final_seed_list(c), (std::vector<std::uint64_t>{1, 2, 3, 4}));
  EXPECT_EQ(more_seeds(c, {1, 2}, 2), (std::vector<std::uint64_t>{3, 4}));
  EXPECT_EQ(more_seeds(c, {1, 2, 3, 4}, 2), (std::vector<std::uint64_t>{5, 6}));
}
