// SPDX-License-Identifier: GPL-3.0-or-later
// The manual cannot go stale: docs/inputs.md is exactly what `demcal inputs --markdown` prints
// (every experiment's field table: units, ranges, defaults), and every input of the field tables
// appears in it; docs/manual.md names every command of `demcal --help`.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "experiments/experiment.hpp"
#include "support/run_demcal.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;
using demcal::testing::slurp;

namespace {}  // namespace

TEST(Docs, TheInputsPageIsWhatTheCommandPrints) {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  const auto r = run_demcal("inputs --markdown");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string page = slurp(fs::path(src) / "docs" / "inputs.md");
  EXPECT_EQ(page, r.output) << "docs/inputs.md is stale: run ./build/release/demcal inputs --markdown > docs/inputs.md";
  for (const auto& info : demcal::experiments::experiment_registry())
    for (const auto& f : info.make()->inputs())
      EXPECT_NE(page.find("| `" + f.name + "` |"), std::string::npos) << f.name;
}

TEST(Docs, TheManualNamesEveryCommand) {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  const std::string manual = slurp(fs::path(src) / "docs" / "manual.md");
  const auto help = run_demcal("--help");
  ASSERT_EQ(help.status, 0) << help.output;
  std::istringstream lines(help.output.substr(help.output.find("Subcommands:")));
  std::string line;
  std::getline(lines, line);
  int commands = 0;
  while (std::getline(lines, line)) {
    std::istringstream w(line);
    std::string name;
    if (!(w >> name)) continue;
    ++commands;
    EXPECT_NE(manual.find("`demcal " + name), std::string::npos) << "docs/manual.md does not describe demcal " << name;
  }
  EXPECT_GE(commands, 10);
}
