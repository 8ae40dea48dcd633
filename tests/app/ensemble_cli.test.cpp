// SPDX-License-Identifier: GPL-3.0-or-later
// A sinkhole case as an ensemble (engine/case_ensemble.hpp) on a small box (80 x 30 mm, gate
// 25 mm, a few hundred grains at S = 5, preparation friction given): `realisations = 3` runs three
// independent packings and drainages and writes, for every measurement, the mean, standard error
// and 95 % interval of the three realisations' values (checked here against the values of their
// own summary.toml files), the banded series and pictures; a second start reads them back. A
// precision rule stops at its cap when the rule cannot be met, and at its minimum when it is loose.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "calib/ensemble.hpp"
#include "support/run_demcal.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;

namespace {
const char* kCase = R"(
[sinkhole]
width = 0.080
soil_height = 0.030
gate_width = 0.025
scale = 5.0
periodic_y = true
layer_height = 0.030
prep_friction = 0.3
prep_rolling_friction = 0.3
max_drain_time = 0.15
after_open = 0.02
stop_after_tc = 1.5
threads = 1
seed = 11
)";

double number(const toml::table& t, const std::string& table, const std::string& key) {
  return t[table][key].value<double>().value_or(NAN);
}
}  // namespace

TEST(EnsembleCli, ThreeRealisationsGiveTheMeanStandardErrorAndIntervalOfEveryMeasurement) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_ensemble");
  std::ofstream(dir / "case.toml") << kCase << "[evaluation]\nrealisations = 3\n";
  const std::string out = (dir / "out").string();
  const auto r = run_demcal("run " + (dir / "case.toml").string() + " -o " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"ensemble.csv", "ensemble.toml", "ensemble.md", "ensemble_series.csv", "ensemble_z_over_Dt.png",
                        "ensemble_strong_contacts.png", "ensemble_lost_mass.png", "ensemble_z_over_Dt.pdf",
                        "seed_11/summary.toml", "seed_12/summary.toml", "seed_13/summary.toml"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  const toml::table e = toml::parse_file((fs::path(out) / "ensemble.toml").string());
  EXPECT_EQ(e["realisations"].value<long long>().value_or(0), 3);
  // the three realisations' own values, summarised by hand: t_{0.975,2} = 4.302653
  for (const char* m : {"critical_time_s", "void_ratio_core", "particles", "stage2_s"}) {
    std::vector<double> v;
    for (const char* s : {"seed_11", "seed_12", "seed_13"})
      v.push_back(toml::parse_file((fs::path(out) / s / "summary.toml").string())[m].value<double>().value_or(NAN));
    const double mean = (v[0] + v[1] + v[2]) / 3;
    double q = 0;
    for (double x : v) q += (x - mean) * (x - mean);
    const double se = std::sqrt(q / 2) / std::sqrt(3.0);
    EXPECT_NEAR(number(e, m, "mean"), mean, 1e-5 * std::fabs(mean)) << m;
    EXPECT_NEAR(number(e, m, "standard_error"), se, 1e-5 * std::fabs(mean) + 1e-12) << m;
    EXPECT_NEAR(number(e, m, "ci95_lo"), mean - 4.302653 * se, 1e-5 * std::fabs(mean) + 1e-12) << m;
    EXPECT_NEAR(number(e, m, "ci95_hi"), mean + 4.302653 * se, 1e-5 * std::fabs(mean) + 1e-12) << m;
    EXPECT_EQ(number(e, m, "n"), 3) << m;
  }
  // independent packings: the realisations differ
  EXPECT_GT(number(e, "void_ratio_core", "sd"), 0);
  EXPECT_GT(number(e, "critical_time_s", "mean"), 0);
  EXPECT_TRUE(std::isfinite(number(e, "lost_mass_kg_at_tc", "mean")));
  // the band holds all three at T = 1 (each realisation's own T_c)
  std::ifstream series(fs::path(out) / "ensemble_series.csv");
  std::string line;
  std::getline(series, line);
  EXPECT_EQ(line.rfind("T,z_whole_over_Dt_mean,z_whole_over_Dt_lo,z_whole_over_Dt_hi,z_whole_over_Dt_n", 0), 0u)
      << line;
  bool at_one = false;
  while (std::getline(series, line)) {
    if (line.rfind("1,", 0) != 0) continue;
    at_one = true;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    EXPECT_EQ(cells[4], "3") << line;
    EXPECT_LE(std::stod(cells[2]), std::stod(cells[1])) << line;
    EXPECT_GE(std::stod(cells[3]), std::stod(cells[1])) << line;
  }
  EXPECT_TRUE(at_one);
  const auto again = run_demcal("run " + (dir / "case.toml").string() + " -o " + out);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("finished earlier"), std::string::npos) << again.output;
  fs::remove_all(dir);
}

TEST(EnsembleCli, APrecisionRuleStopsAtItsCapOrOnceItIsReached) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_ensemble_precision");
  // a 0.01 % interval on T_c cannot be reached with 3 realisations: the cap stops it
  std::ofstream(dir / "tight.toml") << kCase
                                    << "[evaluation]\nprecision = { measurement = \"critical_time_s\", "
                                       "relative_ci95 = 0.0001, min_realisations = 2, max_realisations = 3 }\n";
  const auto tight = run_demcal("run " + (dir / "tight.toml").string() + " -o " + (dir / "tight").string());
  ASSERT_EQ(tight.status, 0) << tight.output;
  const toml::table t = toml::parse_file((dir / "tight" / "ensemble.toml").string());
  EXPECT_EQ(t["realisations"].value<long long>().value_or(0), 3);
  EXPECT_EQ(t["precision"].value<std::string>().value_or(""), "capped");
  EXPECT_NE(tight.output.find("not reached"), std::string::npos) << tight.output;
  // a 1000 % interval is met by the first two
  std::ofstream(dir / "loose.toml") << kCase
                                    << "[evaluation]\nprecision = { measurement = \"void_ratio_core\", "
                                       "relative_ci95 = 10.0, min_realisations = 2, max_realisations = 3 }\n";
  const auto loose = run_demcal("run " + (dir / "loose.toml").string() + " -o " + (dir / "loose").string() + " -q");
  ASSERT_EQ(loose.status, 0) << loose.output;
  const toml::table l = toml::parse_file((dir / "loose" / "ensemble.toml").string());
  EXPECT_EQ(l["realisations"].value<long long>().value_or(0), 2);
  EXPECT_EQ(l["precision"].value<std::string>().value_or(""), "reached");
  EXPECT_FALSE(fs::exists(dir / "loose" / "seed_13"));
  // a rule on an unknown measurement is refused, naming the known ones
  std::ofstream(dir / "bad.toml") << kCase << "[evaluation]\nprecision = { measurement = \"T_c\" }\n";
  const auto bad = run_demcal("run " + (dir / "bad.toml").string() + " -o " + (dir / "bad").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("critical_time_s"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}
