// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal campaign` (engine/campaign.hpp) on a tiny campaign: two tiny sinkhole cases (80 mm box,
// a few hundred grains at S = 5; soil 40 and 30 mm above a 25 mm gate), 2 realisations each, and a
// findings file of two tests. It writes its report (Markdown, PDF, the verdicts as numbers), and a
// campaign killed (SIGKILL) after its first finished realisation, then run again, finishes without
// running that realisation again and gives the uninterrupted campaign's numbers; and its two
// shards (--shard K/N, the Slurm array) with a last --report-only, and two MPI ranks, give the
// whole campaign's numbers (issue 27).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <toml++/toml.h>

#include "support/run_demcal.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;
using demcal::testing::slurp;

namespace {

std::string tiny_case(double soil_height, int seed) {
  return "[sinkhole]\nwidth = 0.080\nsoil_height = " + std::to_string(soil_height) +
         "\ngate_width = 0.025\nscale = 5.0\nperiodic_y = true\nlayer_height = " + std::to_string(soil_height) +
         "\nprep_friction = 0.3\nprep_rolling_friction = 0.3\nmax_drain_time = 0.15\nafter_open = 0.02\n"
         "stop_after_tc = 1.5\nthreads = 1\nseed = " +
         std::to_string(seed) + "\n";
}

// The campaign's files in dir; returns the campaign file.
fs::path write_campaign(const fs::path& dir) {
  std::ofstream(dir / "tiny_deep.toml") << tiny_case(0.040, 11);
  std::ofstream(dir / "tiny_shallow.toml") << tiny_case(0.030, 21);
  std::ofstream(dir / "findings.toml") << R"toml([[finding]]
id = "T1"
statement = "A deeper trigger fails later"
quantity = "T_c(deep) / T_c(shallow)"
kind = "greater"
null = 1.0

[[finding.test]]
label = "deep / shallow"
form = "ratio"
measure = "critical_time_s"
a = "tiny_deep"
b = "tiny_shallow"

[[finding]]
id = "T2"
statement = "The deep case's void ratio is near 0.7"
quantity = "mean void ratio of the core"
kind = "equivalence"
lo = 0.3
hi = 1.5

[[finding.test]]
label = "deep"
form = "mean"
measure = "void_ratio_core"
case = "tiny_deep"
)toml";
  std::ofstream(dir / "campaign.toml") << R"([campaign]
title = "A tiny campaign"
findings = "findings.toml"
slots = 2

[evaluation]
realisations = 2

[cases]
configs = ["tiny_deep.toml", "tiny_shallow.toml"]
)";
  return dir / "campaign.toml";
}

std::vector<double> column(const fs::path& csv, const std::string& name) {
  std::ifstream in(csv);
  std::string line, cell;
  std::getline(in, line);
  std::size_t at = 0, k = 0;
  for (std::stringstream h(line); std::getline(h, cell, ','); ++k)
    if (cell == name) at = k;
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::stringstream r(line);
    for (std::size_t q = 0; q <= at; ++q) std::getline(r, cell, ',');
    v.push_back(std::stod(cell));
  }
  return v;
}

}  // namespace

TEST(CampaignCli, ATinyCampaignWritesItsReportWithTheVerdicts) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_campaign");
  const fs::path cfg = write_campaign(dir);
  const std::string out = (dir / "out").string();
  const auto r = run_demcal("campaign " + cfg.string() + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f :
       {"REPORT.md", "REPORT.pdf", "verdicts.toml", "campaign_log.csv", "cases.md", "cases/tiny_deep/ensemble.csv",
        "cases/tiny_shallow/ensemble.csv", "cases/tiny_deep/seed_12/summary.toml",
        "cases/tiny_deep/seed_11/packing_summary.toml"})  // written before its drainage
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  EXPECT_EQ(slurp(fs::path(out) / "REPORT.pdf").substr(0, 5), "%PDF-");
  const std::string md = slurp(fs::path(out) / "REPORT.md");
  EXPECT_NE(md.find("| T1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("## Cost"), std::string::npos);
  EXPECT_NE(md.find("| tiny_deep | 2 |"), std::string::npos) << md;  // each ensemble's cost, part by part
  const toml::table v = toml::parse_file((fs::path(out) / "verdicts.toml").string());
  const toml::array& rows = *v["verdict"].as_array();
  ASSERT_EQ(rows.size(), 2u);
  // the ratio's estimate is the ratio of the two ensembles' mean T_c
  const auto deep = column(fs::path(out) / "cases/tiny_deep/ensemble.csv", "critical_time_s");
  const auto shallow = column(fs::path(out) / "cases/tiny_shallow/ensemble.csv", "critical_time_s");
  ASSERT_EQ(deep.size(), 2u);
  ASSERT_EQ(shallow.size(), 2u);
  const double ratio = (deep[0] + deep[1]) / (shallow[0] + shallow[1]);
  EXPECT_NEAR(rows[0].as_table()->get("estimate")->value<double>().value_or(NAN), ratio, 1e-5 * ratio);
  const std::string verdict = rows[0].as_table()->get("verdict")->value<std::string>().value_or("");
  EXPECT_TRUE(verdict == "supported" || verdict == "not resolved" || verdict == "contradicted") << verdict;
  // the void ratio of these loose boxes lies well inside [0.3, 1.5]: the equivalence holds
  EXPECT_EQ(rows[1].as_table()->get("verdict")->value<std::string>().value_or(""), "supported");
  // a second start runs nothing and writes the same verdicts (--resume, as a stopped campaign's
  // message says to continue it, is accepted)
  const auto again = run_demcal("campaign " + cfg.string() + " -o " + out + " --resume");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(again.output.find("finished tiny"), std::string::npos) << again.output;
  // a realisation resumed from its kept packing: its total_wall_s is the last invocation's alone, the
  // packing's own time (10 h here) is what it cost (the table showed total - drainage, seconds)
  const fs::path sum = fs::path(out) / "cases/tiny_deep/seed_11/summary.toml";
  std::string text = slurp(sum);
  const std::size_t at = text.find("packing_wall_s = ");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, text.find('\n', at) - at, "packing_wall_s = 36000");
  std::ofstream(sum) << text;
  ASSERT_EQ(run_demcal("campaign " + cfg.string() + " -o " + out + " --report-only").status, 0);
  const std::string redone = slurp(fs::path(out) / "REPORT.md");
  EXPECT_NE(redone.find("| tiny_deep | 2 | 10h00m |"), std::string::npos) << redone;
}

TEST(CampaignCli, AKilledCampaignFinishesWithoutRepeatingAFinishedRealisation) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_campaign_kill");
  const fs::path cfg = write_campaign(dir);
  const std::string ref = (dir / "ref").string(), out = (dir / "killed").string();
  ASSERT_EQ(run_demcal("campaign " + cfg.string() + " -o " + ref).status, 0);
  const auto killed = run_demcal("campaign " + cfg.string() + " -o " + out, "DEMCAL_FAULT_KILL_AFTER_REALISATIONS=1");
  ASSERT_NE(killed.status, 0) << killed.output;
  // which realisation finished before the kill, and its summary as it was
  std::vector<fs::path> done;
  for (const char* c : {"tiny_deep", "tiny_shallow"})
    for (const char* s : {"seed_11", "seed_12", "seed_21", "seed_22"})
      if (fs::exists(fs::path(out) / "cases" / c / s / "summary.toml")) done.push_back(fs::path(out) / "cases" / c / s);
  ASSERT_EQ(done.size(), 1u) << killed.output;
  // the cost log keeps what the killed invocation finished: its realisation and the elapsed time up
  // to it (the log was written only at the end, so a killed campaign's time was lost)
  const std::string log = slurp(fs::path(out) / "campaign_log.csv");
  EXPECT_NE(log.find(",cases,"), std::string::npos) << log;
  EXPECT_NE(log.find(",realisations (elapsed),"), std::string::npos) << log;
  const std::string before = slurp(done[0] / "summary.toml");
  const auto resumed = run_demcal("campaign " + cfg.string() + " -o " + out);
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(slurp(done[0] / "summary.toml"), before) << "the finished realisation ran again";
  std::size_t finished = 0;
  for (std::size_t p = 0; (p = resumed.output.find("   finished tiny", p)) != std::string::npos; ++p) ++finished;
  EXPECT_EQ(finished, 3u) << resumed.output;
  // every realisation's numbers are those of the campaign that was never killed
  for (const char* c : {"tiny_deep", "tiny_shallow"})
    for (const char* m : {"critical_time_s", "void_ratio_core", "particles"})
      EXPECT_EQ(column(fs::path(out) / "cases" / c / "ensemble.csv", m),
                column(fs::path(ref) / "cases" / c / "ensemble.csv", m))
          << c << " " << m;
}

TEST(CampaignCli, TwoShardsAndAReportGiveTheWholeCampaign) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_campaign_shards");
  const fs::path cfg = write_campaign(dir);
  const std::string ref = (dir / "ref").string(), out = (dir / "sharded").string();
  ASSERT_EQ(run_demcal("campaign " + cfg.string() + " -o " + ref).status, 0);
  const auto s0 = run_demcal("campaign " + cfg.string() + " -o " + out + " --shard 0/2");
  ASSERT_EQ(s0.status, 0) << s0.output;
  EXPECT_FALSE(fs::exists(fs::path(out) / "REPORT.md")) << "a shard writes no report";
  EXPECT_TRUE(fs::exists(fs::path(out) / "cases/tiny_deep/seed_11/summary.toml"));
  EXPECT_FALSE(fs::exists(fs::path(out) / "cases/tiny_shallow/seed_21")) << "the other shard's ensemble";
  ASSERT_EQ(run_demcal("campaign " + cfg.string() + " -o " + out + " --shard 1/2").status, 0);
  const auto rep = run_demcal("campaign " + cfg.string() + " -o " + out + " --report-only");
  ASSERT_EQ(rep.status, 0) << rep.output;
  for (const char* c : {"tiny_deep", "tiny_shallow"})
    EXPECT_EQ(column(fs::path(out) / "cases" / c / "ensemble.csv", "critical_time_s"),
              column(fs::path(ref) / "cases" / c / "ensemble.csv", "critical_time_s"))
        << c;
  EXPECT_TRUE(fs::exists(fs::path(out) / "REPORT.pdf"));
  // --only: one ensemble, then the report sees it complete and the other not yet
  const std::string part = (dir / "only").string();
  const auto only = run_demcal("campaign " + cfg.string() + " -o " + part + " --only tiny_shallow");
  ASSERT_EQ(only.status, 0) << only.output;
  EXPECT_TRUE(fs::exists(fs::path(part) / "cases/tiny_shallow/seed_22/summary.toml"));
  EXPECT_FALSE(fs::exists(fs::path(part) / "cases/tiny_deep/seed_11"));
  ASSERT_EQ(run_demcal("campaign " + cfg.string() + " -o " + part + " --report-only").status, 0);
  EXPECT_NE(slurp(fs::path(part) / "REPORT.md").find("1 of the 2 ensembles are complete"), std::string::npos);
  EXPECT_EQ(run_demcal("campaign " + cfg.string() + " -o " + part + " --only tiny_nowhere").status, 2);
  {  // without [evaluation] the cases run one realisation each: said, exit 2 (it was SIGABRT from a slot)
    std::string text = slurp(cfg);
    text.replace(text.find("[evaluation]\nrealisations = 2\n"), 30, "");
    std::ofstream(dir / "one.toml") << text;
    const auto one = run_demcal("campaign " + (dir / "one.toml").string() + " -o " + (dir / "one").string());
    EXPECT_EQ(one.status, 2) << one.output;
    EXPECT_NE(one.output.find("runs one realisation"), std::string::npos) << one.output;
  }
  EXPECT_EQ(run_demcal("campaign " + cfg.string() + " -o " + part + " --only scaling/tiny_deep").status, 2)
      << "a case's name is not a scaling study's";
  for (const char* bad : {"2/2", "1", "a/b", "-1/3", "1/0"})
    EXPECT_EQ(run_demcal("campaign " + cfg.string() + " -o " + out + " --shard " + bad).status, 2) << bad;
}

TEST(CampaignCli, TwoMpiRanksShareTheRealisationsAndGiveTheOneProcessNumbers) {
#if !defined(DEMCAL_TESTS_HAVE_MPI)
  GTEST_SKIP() << "demcal was built without MPI (OpenMPI not found at configure time)";
#else
  if (std::system("command -v " DEMCAL_MPIEXEC " > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "no " DEMCAL_MPIEXEC " on PATH";
  const fs::path dir = demcal::testing::fresh_dir("demcal_campaign_mpi");
  const fs::path cfg = write_campaign(dir);
  const std::string ref = (dir / "ref").string(), out = (dir / "mpi").string();
  ASSERT_EQ(run_demcal("campaign " + cfg.string() + " -o " + ref).status, 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);  // root in a container; --oversubscribe: ctest runs others beside it
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const auto mpi = run_demcal("campaign " + cfg.string() + " -o " + out, DEMCAL_MPIEXEC " -np 2 --oversubscribe");
  ASSERT_EQ(mpi.status, 0) << mpi.output;
  EXPECT_NE(mpi.output.find("2 rank(s)"), std::string::npos) << mpi.output;
  EXPECT_NE(mpi.output.find("(rank 1;"), std::string::npos) << "rank 1 ran none: " << mpi.output;
  std::size_t banners = 0;
  for (std::size_t p = 0; (p = mpi.output.find("campaign round 1", p)) != std::string::npos; ++p) ++banners;
  EXPECT_EQ(banners, 1u) << "only rank 0 speaks: " << mpi.output;
  for (const char* c : {"tiny_deep", "tiny_shallow"})
    for (const char* m : {"critical_time_s", "void_ratio_core", "max_w_mm_at_tc"})
      EXPECT_EQ(column(fs::path(out) / "cases" / c / "ensemble.csv", m),
                column(fs::path(ref) / "cases" / c / "ensemble.csv", m))
          << c << " " << m;
  EXPECT_EQ(slurp(fs::path(out) / "verdicts.toml").substr(slurp(fs::path(out) / "verdicts.toml").find('\n')),
            slurp(fs::path(ref) / "verdicts.toml").substr(slurp(fs::path(ref) / "verdicts.toml").find('\n')));
#endif
}
