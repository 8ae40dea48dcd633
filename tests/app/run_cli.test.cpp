// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 13, items 4 and 5: `demcal run` killed at a checkpoint's rename (between writing the new
// file and moving it into place, the worst instant) and resumed gives every output of the
// uninterrupted run: the particle state, series.csv row for row, stages.csv (but its wall times),
// the snapshots with one time value each, and no temporary file left. A folder that holds a run is
// refused without --resume or --force, and a folder another run is writing is refused.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/checkpoint.hpp"
#include "io/hdf5_file.hpp"
#include "support/run_demcal.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;
using demcal::testing::slurp;

namespace {

std::string scene() {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  return (fs::path(src ? src : ".") / "tests" / "fixtures" / "tiny_trapdoor.toml").string();
}

// A shell loop that waits (at most 30 s) until `file` exists: a run's config.toml says that main()
// has installed its signal handlers and the run holds its folder's lock.
std::string wait_for(const fs::path& file) {
  return "n=0; while [ ! -e " + file.string() + " ] && [ $n -lt 600 ]; do sleep 0.05; n=$((n + 1)); done; ";
}

std::string without_last_column(const std::string& csv) {
  std::string kept;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) kept += line.substr(0, line.rfind(',')) + "\n";
  return kept;
}

std::vector<double> snapshot_times(const fs::path& dir) {
  demcal::io::H5File f((dir / "snapshots.h5").string(), demcal::io::H5File::Mode::Read);
  std::vector<double> t;
  for (int k = 0;; ++k) {
    char g[32];
    std::snprintf(g, sizeof g, "/snapshot_%06d", k);
    if (!f.exists(g)) break;
    t.push_back(f.attr_double(g, "time"));
  }
  return t;
}

}  // namespace

TEST(RunCli, KilledAtACheckpointRenameAndResumedGivesTheUninterruptedOutputs) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_run_kill");
  const auto ref = run_demcal("run " + scene() + " -o " + (dir / "ref").string() + " -t 1 -q");
  ASSERT_EQ(ref.status, 0) << ref.output;
  const auto ref_state = demcal::io::read_checkpoint((dir / "ref" / "checkpoint.h5").string());
  const auto ref_times = snapshot_times(dir / "ref");
  for (std::size_t k = 1; k < ref_times.size(); ++k) EXPECT_LT(ref_times[k - 1], ref_times[k]) << "snapshot " << k;
  // commit 2: the checkpoint at the end of the fill, before any neighbour list (its resume was
  // refused: "x_ref holds 0 values"); 60 and 160: periodic checkpoints in the settling and the
  // drainage; 203: near the end
  for (int at : {2, 60, 160, 203}) {
    const fs::path b = dir / ("killed_at_" + std::to_string(at));
    const auto killed = run_demcal("run " + scene() + " -o " + b.string() + " -t 1 -q",
                                   "DEMCAL_FAULT_KILL_AT_COMMIT=" + std::to_string(at));
    ASSERT_NE(killed.status, 0) << "commit " << at << " was never reached: " << killed.output;
    const auto resumed = run_demcal("run " + scene() + " -o " + b.string() + " -t 1 -q --resume");
    ASSERT_EQ(resumed.status, 0) << resumed.output;
    EXPECT_EQ(slurp(b / "series.csv"), slurp(dir / "ref" / "series.csv")) << "killed at commit " << at;
    EXPECT_EQ(without_last_column(slurp(b / "stages.csv")), without_last_column(slurp(dir / "ref" / "stages.csv")));
    EXPECT_EQ(snapshot_times(b), ref_times) << "killed at commit " << at;
    const auto state = demcal::io::read_checkpoint((b / "checkpoint.h5").string());
    ASSERT_EQ(state.particles.size(), ref_state.particles.size());
    EXPECT_EQ(state.step, ref_state.step);
    for (std::size_t i = 0; i < state.particles.size(); ++i)
      for (int a = 0; a < 3; ++a)
        ASSERT_EQ(state.particles.x[i][a], ref_state.particles.x[i][a])
            << "particle " << i << ", killed at commit " << at;
    for (const auto& e : fs::directory_iterator(b))
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path() << " left behind";
  }
}

TEST(RunCli, AFolderWithARunIsRefusedWithoutResumeOrForce) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_run_protect");
  const std::string out = (dir / "out").string();
  ASSERT_EQ(run_demcal("run " + scene() + " -o " + out + " -t 1 -q").status, 0);
  const std::string before = slurp(fs::path(out) / "series.csv");
  const auto again = run_demcal("run " + scene() + " -o " + out + " -t 1 -q");
  EXPECT_EQ(again.status, 2) << again.output;
  EXPECT_NE(again.output.find("holds an earlier run"), std::string::npos) << again.output;
  EXPECT_EQ(slurp(fs::path(out) / "series.csv"), before);  // untouched
  const auto forced = run_demcal("run " + scene() + " -o " + out + " -t 1 -q --force");
  EXPECT_EQ(forced.status, 0) << forced.output;
  // Two runs into one folder at once: the second is refused while the first writes. The second
  // starts once the first has written its config.toml, so holds the folder's lock (a fixed 0.3 s
  // may come before that on a loaded machine).
  const fs::path two = dir / "two";
  const std::string cmd = std::string(DEMCAL_EXE) + " run " + scene() + " -o " + two.string() + " -t 1 -q";
  const std::string first_started = wait_for(two / "config.toml");
  const int rc =
      std::system(("( " + cmd + " > " + (dir / "first.txt").string() + " 2>&1 & ); " + first_started + cmd + " > " +
                   (dir / "second.txt").string() + " 2>&1; echo $? > " + (dir / "second_rc.txt").string() + "; wait")
                      .c_str());
  ASSERT_EQ(rc, 0);
  EXPECT_EQ(slurp(dir / "second_rc.txt"), "2\n") << slurp(dir / "second.txt");
  EXPECT_NE(slurp(dir / "second.txt").find("being written by another demcal process"), std::string::npos)
      << slurp(dir / "second.txt");
}

// Issue 13, item 11: SIGINT ended a run without a word. Now it says where the run stands and the
// command that continues it, then ends as the signal would (status 130); the folder's lock goes
// with the process, so --resume or --force can go on. The signal goes once the run has written its config.toml, so
// after main() has installed the handler: a fixed 0.3 s came before it on a loaded machine (the process still loading
// its libraries; status 130 from the default action, no message).
TEST(RunCli, AnInterruptSaysWhereTheRunStandsAndHowToContinue) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_run_sigint");
  const std::string out = (dir / "run").string();
  const std::string interrupt_once_started =
      "sh -c '\"$@\" & p=$!; " + wait_for(fs::path(out) / "config.toml") + "kill -INT $p; wait $p' _";
  const auto r = run_demcal("run " + scene() + " -o " + out + " -t 1", interrupt_once_started);
  ASSERT_EQ(r.status, 130) << r.output;
  EXPECT_NE(r.output.find("demcal: interrupted (SIGINT)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("what had finished is on disk"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("continue with: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(out + " -t 1 --resume"), std::string::npos) << r.output;
  const auto again = run_demcal("run " + scene() + " -o " + out + " -t 1 -q --force");
  EXPECT_EQ(again.status, 0) << again.output;
}

// Issue 14, item 6: a scene names its law with contact_model; each registered law runs the scene.
TEST(RunCli, ASceneRunsWithEveryRegisteredContactModel) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_run_models");
  std::string base = slurp(scene());
  const auto models = run_demcal("models");
  ASSERT_EQ(models.status, 0);
  for (const char* name : {"hertz_mindlin_epsd2", "hertz_mindlin_cdt", "hooke_history"}) {
    EXPECT_NE(models.output.find(name), std::string::npos) << models.output;
    std::string text = base;
    text.replace(text.find("contact_model = \"hertz_mindlin_epsd2\""), 37,
                 std::string("contact_model = \"") + name + "\"");
    if (std::string(name) == "hooke_history")  // its springs, and no rolling resistance
      for (std::size_t at; (at = text.find("rolling_friction = 0.3")) != std::string::npos;)
        text.replace(at, 22, "rolling_friction = 0.0\nnormal_stiffness = 2e4");
    const std::string cfg = (dir / (std::string(name) + ".toml")).string();
    std::ofstream(cfg) << text;
    const auto r = run_demcal("run " + cfg + " -o " + (dir / name).string() + " -t 1 -q");
    EXPECT_EQ(r.status, 0) << name << ": " << r.output;
    EXPECT_NE(r.output.find("removed"), std::string::npos) << name << ": " << r.output;
  }
}
