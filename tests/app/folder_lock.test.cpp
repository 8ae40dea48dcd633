// SPDX-License-Identifier: GPL-3.0-or-later
// Every study locks its output folder while it writes it (engine/output_dir.hpp, DirectoryLock).
// Issue 30 item 18: `demcal sweep A.toml -o F & demcal sweep B.toml -o F` both exited 0, both said
// they had written sweep.csv, and A's results were gone. Now the second is refused with status 2,
// naming the process that holds the folder, and the first finishes with its own table.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "support/run_demcal.hpp"
#include "support/tiny_cylinder.hpp"

namespace fs = std::filesystem;
using demcal::testing::fresh_dir;
using demcal::testing::run_demcal;

TEST(FolderLock, ASecondStudyOnTheSameFolderIsRefusedAndTheFirstKeepsItsResults) {
  const fs::path d = fresh_dir("demcal_folder_lock");
  const std::string sweep = std::string(demcal::testing::kTinyStudyOneSeed) +
                            "[sweep]\nset = { rolling_friction = 0.3 }\n[[sweep.axis]]\nparameter = \"friction\"\n";
  std::ofstream(d / "a.toml") << sweep << "values = [0.3]\n";
  std::ofstream(d / "b.toml") << sweep << "values = [0.5]\n";
  const std::string out = (d / "F").string();
  // A in the background; B once A holds the folder (its lock file names A's pid)
  const std::string a_log = (d / "a.log").string();
  ASSERT_EQ(std::system(("(" + std::string(DEMCAL_EXE) + " sweep " + (d / "a.toml").string() + " -o " + out + " -q > " +
                         a_log + " 2>&1; echo $? > " + (d / "a.status").string() + ") &")
                            .c_str()),
            0);
  for (int i = 0; i < 200 && demcal::testing::slurp(fs::path(out) / ".demcal.lock").empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto b = run_demcal("sweep " + (d / "b.toml").string() + " -o " + out + " -q");
  EXPECT_EQ(b.status, 2) << b.output;
  EXPECT_NE(b.output.find("is being written by another demcal process"), std::string::npos) << b.output;
  for (int i = 0; i < 1200 && demcal::testing::slurp(d / "a.status").empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(demcal::testing::slurp(d / "a.status"), "0\n") << demcal::testing::slurp(a_log);
  const std::string table = demcal::testing::slurp(fs::path(out) / "sweep.csv");
  EXPECT_NE(table.find("0.3"), std::string::npos) << table;
  fs::remove_all(d);
}
