// SPDX-License-Identifier: GPL-3.0-or-later
// Every study and sinkhole case committed under experiments/ reads without error: the physical
// ranges of the field tables (core/fields.hpp) refuse nothing a committed study uses.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/campaign_plan.hpp"
#include "engine/sinkhole_case.hpp"
#include "engine/study_config.hpp"

namespace fs = std::filesystem;
using namespace demcal;

TEST(CommittedConfigs, EveryStudyAndCaseUnderExperimentsReads) {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  int studies = 0, cases = 0, joint = 0, campaigns = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(src) / "experiments")) {
    if (e.path().extension() != ".toml") continue;
    std::ifstream in(e.path());
    std::stringstream text;
    text << in.rdbuf();
    const toml::table t = toml::parse(text.str());
    const std::string path = e.path().string();
    if (t.contains("objective")) {
      ++joint;   // a study of the calibration engine: its measured fields are made by its run.sh
      continue;  // (tests/app/joint_cli.test.cpp reads and runs one)
    }
    if (t.contains("campaign")) {  // the campaign, every case and scaling study it names, each ensemble's rule
      EXPECT_NO_THROW({
        const auto c = engine::read_campaign(path);
        const auto all = engine::campaign_ensembles(c, "out/never_written");
        EXPECT_EQ(all.size(), c.cases.size() + 3 * c.scaling.size()) << path;
        for (const auto& en : all) EXPECT_TRUE(en.c.is_ensemble()) << path << ": " << en.name;
        engine::check_findings(c, all);  // every finding's test names a measure and a case of it
      }) << path;
      ++campaigns;
      continue;
    }
    if (t.contains("sinkhole")) {
      EXPECT_NO_THROW(engine::load_sinkhole_case(text.str(), path)) << path;
      ++cases;
    } else if (t.contains("test") || t.contains("parameter") || t.contains("sweep") || t.contains("sensitivity")) {
      EXPECT_NO_THROW(engine::load_study_text(text.str(), path)) << path;
      ++studies;
    }
  }
  EXPECT_GE(studies, 8);
  EXPECT_GE(cases, 8);
  EXPECT_GE(joint, 1);
  EXPECT_GE(campaigns, 1);
}
