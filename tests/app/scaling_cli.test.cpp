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

#include "support/run_demcal.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;

TEST(ScalingCli, SmallBoxAtTwoFactors) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_scaling");
  std::ofstream(dir / "case.toml") << R"(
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
