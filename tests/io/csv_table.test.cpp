// SPDX-License-Identifier: GPL-3.0-or-later
// The CSV tables that --redraw reads back: numbers written by io::exact read back to the last bit,
// a torn row is refused naming the file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/error.hpp"
#include "io/csv_table.hpp"

using namespace demcal;

TEST(CsvTable, ExactNumbersReadBackToTheLastBit) {
  const double vs[] = {0.1 + 0.2, 1.0 / 3.0, 29.450512345678912, 1e-300, -4.9e-324, 0.05, 12345678901234567.0};
  const auto path = std::filesystem::temp_directory_path() / ("demcal_csv_" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream f(path);
    f << "# a comment\nvalue,name\n";
    for (double v : vs) f << io::exact(v) << ",row\n";
    f << io::exact(NAN) << ",last\n";
  }
  EXPECT_EQ(io::exact(0.05), "0.05");  // the shortest text, not 17 digits
  const io::CsvTable t = io::read_csv_table(path.string());
  ASSERT_EQ(t.rows.size(), std::size(vs) + 1);
  for (std::size_t i = 0; i < std::size(vs); ++i) EXPECT_EQ(t.at(i, "value"), vs[i]) << io::exact(vs[i]);
  EXPECT_TRUE(std::isnan(t.at(std::size(vs), "value")));
  EXPECT_TRUE(std::isnan(t.at(0, "name")));  // text: kept in t.text
  EXPECT_EQ(t.text[0][1], "row");
  EXPECT_THROW(t.column("missing"), InputError);
  {
    std::ofstream f(path, std::ios::app);
    f << "0.5\n";  // a torn last line
  }
  try {
    io::read_csv_table(path.string());
    FAIL() << "a torn row was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(", line 11: 1 cells, the header has 2"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}
