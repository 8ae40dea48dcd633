// SPDX-License-Identifier: GPL-3.0-or-later
// A sweep point says where it is while it runs (engine/batch_study.hpp): the lab's 100 mm cylinder
// ran an hour and more without a line. Here every status the evaluator gives becomes a line.
#include "engine/batch_study.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "engine/report.hpp"
#include "engine/study_config.hpp"
#include "support/tiny_cylinder.hpp"

using namespace demcal;

TEST(BatchStudy, ARunningPointSaysItsSeedStageAndSimulatedTime) {
  const std::string dir = (std::filesystem::temp_directory_path() / "demcal_batch_status").string();
  std::filesystem::remove_all(dir);
  const engine::StudyConfig c = engine::load_study_text(demcal::testing::kTinyStudyOneSeed, "tiny.toml");
  std::vector<std::string> lines;
  const report::ScopedSink sink([&](report::Channel, std::string_view t) { lines.emplace_back(t); });
  const auto evaluate = engine::aor_point_evaluator(c, c.test, {"rolling_friction"}, dir, false, 1e-9);
  const calib::Evaluation e = evaluate({0, {0.3}});
  ASSERT_FALSE(e.failed) << e.message;
  int status_lines = 0;
  for (const std::string& l : lines)
    status_lines +=
        l.find("... point 1, seed 1: ") != std::string::npos && l.find(" s simulated, ") != std::string::npos;
  EXPECT_GT(status_lines, 3) << (lines.empty() ? std::string("no line") : lines.front());
  // and none with the lines off
  lines.clear();
  const auto quiet = engine::aor_point_evaluator(c, c.test, {"rolling_friction"}, dir, false, 0.0);
  ASSERT_FALSE(quiet({0, {0.3}}).failed);
  for (const std::string& l : lines) EXPECT_EQ(l.find("... point"), std::string::npos) << l;
}
