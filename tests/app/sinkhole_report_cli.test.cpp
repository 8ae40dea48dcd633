// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal sinkhole-report` reads series.csv with the one CSV reader (io/csv_table): a torn or
// non-numeric row is an input error naming the file and the line, not a row silently dropped (or
// an uncaught std::stod exception).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/run_demcal.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;

TEST(SinkholeReportCli, ATornSeriesRowIsAnErrorNamingTheFileAndLine) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_report_torn");
  const fs::path c = dir / "case";
  fs::create_directories(c);
  std::ofstream(c / "summary.toml") << "case = \"torn\"\ncritical_time_s = 0.01\nsoil_height_m = 0.03\n"
                                       "gate_width_m = 0.02\n";
  std::ofstream(c / "series.csv") << "t_s,particles,lost\n0.001,100,0\n0.002,100\n";
  const auto r = run_demcal("sinkhole-report " + c.string() + " -o " + (dir / "report").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("series.csv, line 3: 2 cells, the header has 3"), std::string::npos) << r.output;
  fs::remove_all(dir);
}
