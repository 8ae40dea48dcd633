// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal scaling` end to end on a small box (80 x 30 mm, gate 25 mm, a few hundred grains at
// S = 4 and 5, preparation friction given, no fit): both runs find T_c, the table compares them on
// the common grid (the reference's field against itself is not listed; the other's NRMSE is finite
// and below 1), the pictures are written, and a second start re-uses both finished runs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "support/run_demcal.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;

namespace {
// The small box of both tests: preparation friction given (no fit), a few hundred grains.
const char* kSmallBox = R"(
[sinkhole]
width = 0.080
soil_height = 0.030
gate_width = 0.025
periodic_y = true
layer_height = 0.030
prep_friction = 0.3
prep_rolling_friction = 0.3
max_drain_time = 0.2
after_open = 0.02
threads = 1
seed = 5
)";
}  // namespace

TEST(ScalingCli, SmallBoxAtTwoFactors) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_scaling");
  std::ofstream(dir / "case.toml") << kSmallBox;
  std::ofstream(dir / "scaling.toml") << R"(
[scaling]
case = "case.toml"
factors = [5, 4]
reference = 4
set = { stop_after_tc = 1.5 }
)";
  const std::string out = (dir / "out").string();
  const auto r = run_demcal("scaling " + (dir / "scaling.toml").string() + " -o " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"scaling.md", "scaling.csv", "z_over_Dt.png", "w_Tc_S4.png", "w_Tc_S5.png",
                        "w_difference_S5.png", "S4/summary.toml", "S5/summary.toml",
                        // every picture also as PDF (issue 17 item 4), the copied fields too
                        "z_over_Dt.pdf", "w_difference_S5.pdf", "w_Tc_S4.pdf", "w_Tc_S5.pdf"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  std::ifstream csv(fs::path(out) / "scaling.csv");
  std::string line;
  std::getline(csv, line);
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_GE(v.size(), 7u) << line;
    ++rows;
    EXPECT_TRUE(std::isfinite(v[3]) && v[3] > 0) << "T_c: " << line;
    if (v[0] == 4) {
      EXPECT_EQ(v[4], 1.0);  // T_c / T_c,ref of the reference
    } else {
      EXPECT_TRUE(std::isfinite(v[5]) && v[5] > 0 && v[5] < 1) << "NRMSE: " << line;
      EXPECT_GT(v[6], 20) << "nodes compared: " << line;
      EXPECT_LT(v[1], 1000);  // fewer grains at the larger S
    }
  }
  EXPECT_EQ(rows, 2);
  const auto again = run_demcal("scaling " + (dir / "scaling.toml").string() + " -o " + out + " -q");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("S = 4: finished earlier"), std::string::npos) << again.output;
  std::ofstream(dir / "bad.toml") << "[scaling]\ncase = \"case.toml\"\nfactors = [3, 4]\nreference = 2\n";
  const auto bad = run_demcal("scaling " + (dir / "bad.toml").string() + " -o " + out + "_bad");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("reference"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

// Every factor an ensemble of 3 realisations ([evaluation] of the scaling file): each S<S>/ holds
// the three realisations and their ensemble.toml, and scaling.csv gives T_c with its interval and
// standard error (the ensemble's own), the ratio's interval around 1 at the reference, and the
// NRMSE over the pairs of realisations.
TEST(ScalingCli, EveryFactorAnEnsembleOfThreeRealisations) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_scaling_ensemble");
  std::ofstream(dir / "case.toml") << kSmallBox;
  std::ofstream(dir / "scaling.toml") << R"(
[scaling]
case = "case.toml"
factors = [6, 5]
reference = 5
set = { stop_after_tc = 1.5 }
[evaluation]
realisations = 3
)";
  const std::string out = (dir / "out").string();
  const auto r = run_demcal("scaling " + (dir / "scaling.toml").string() + " -o " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"scaling.md", "z_over_Dt.png", "S5/ensemble.toml", "S6/ensemble.toml", "S5/seed_7/summary.toml",
                        "S6/seed_5/summary.toml", "w_difference_S6.png"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  std::ifstream csv(fs::path(out) / "scaling.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_NE(line.find("realisations,critical_time_lo_s,critical_time_hi_s,tc_ratio_lo,tc_ratio_hi"), std::string::npos);
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 21u) << line;
    ++rows;
    EXPECT_EQ(v[11], 3) << line;                        // realisations
    EXPECT_TRUE(v[12] < v[3] && v[3] < v[13]) << line;  // T_c inside its interval
    EXPECT_GT(v[18], 0) << line;                        // its standard error
    const toml::table e = toml::parse_file((fs::path(out) / (v[0] == 5 ? "S5" : "S6") / "ensemble.toml").string());
    EXPECT_NEAR(e["critical_time_s"]["mean"].value_or(0.0), v[3], 1e-5 * v[3]) << line;
    EXPECT_NEAR(e["critical_time_s"]["standard_error"].value_or(0.0), v[18], 1e-4 * v[18]) << line;
    if (v[0] == 5) {
      EXPECT_EQ(v[4], 1.0);
      EXPECT_TRUE(v[14] < 1.0 && v[15] > 1.0) << line;  // a ratio of a mean to itself: 1 inside
    } else {
      EXPECT_TRUE(v[16] <= v[5] && v[5] <= v[17]) << line;  // NRMSE inside its interval
    }
  }
  EXPECT_EQ(rows, 2);
  std::ifstream md(fs::path(out) / "scaling.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("Realisation floor"), std::string::npos) << text.str();
  fs::remove_all(dir);
}
