// SPDX-License-Identifier: GPL-3.0-or-later
// Every study and sinkhole case committed under experiments/ reads without error: the physical
// ranges of the field tables (core/fields.hpp) refuse nothing a committed study uses.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/sinkhole_case.hpp"
#include "engine/study_config.hpp"

namespace fs = std::filesystem;
using namespace demcal;

TEST(CommittedConfigs, EveryStudyAndCaseUnderExperimentsReads) {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  int studies = 0, cases = 0, joint = 0;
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
}
