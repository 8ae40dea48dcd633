// SPDX-License-Identifier: GPL-3.0-or-later
// Batches end to end on the tiny cylinder (20 mm, ~300 spheres):
//  - `mpirun -np 2 demcal sweep` gives the same evaluation log as the serial run (point by point:
//    parameters, seeds and angles bit for bit), both ranks evaluate, and a point that fails is
//    logged as failed while the others complete (skipped where demcal was built without MPI or
//    mpirun is missing);
//  - `mpirun -np 2 demcal calibrate` writes the same logs and result as one process;
//  - `demcal sensitivity` (Morris + quadratic surface) writes its tables and pictures, the AoR rises
//    with the rolling friction (mu > 0), and --resume answers every point from the log.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "io/csv_table.hpp"
#include "io/evaluation_log.hpp"
#include "engine/study_config.hpp"
#include "support/run_demcal.hpp"
#include "support/tiny_cylinder.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;
using demcal::testing::slurp;

namespace {

const std::string kSweep = std::string(demcal::testing::kTinyStudyOneSeed) + R"([sweep]
set = { rolling_friction = 0.3 }
[[sweep.axis]]
parameter = "fill_solid_fraction"
values = [0.75, 0.05, 0.8]
)";

std::map<std::int64_t, demcal::calib::Evaluation> by_index(const std::string& log, const std::string& config) {
  demcal::io::Hdf5EvaluationLog l(log, {"fill_solid_fraction"}, config, true);
  std::map<std::int64_t, demcal::calib::Evaluation> m;
  for (const auto& e : l.evaluations()) m[e.index] = e;
  return m;
}

}  // namespace

TEST(MpiSweep, TwoRanksWriteTheSameLogAsOneProcess) {
#if !defined(DEMCAL_TESTS_HAVE_MPI)
  GTEST_SKIP() << "demcal was built without MPI (OpenMPI not found at configure time)";
#else
  if (std::system("command -v " DEMCAL_MPIEXEC " > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "no " DEMCAL_MPIEXEC " on PATH";
  const fs::path dir = demcal::testing::fresh_dir("demcal_mpi_sweep");
  const std::string cfg = (dir / "sweep.toml").string();
  std::ofstream(cfg) << kSweep;
  const auto serial = run_demcal("sweep " + cfg + " -o " + (dir / "serial").string());
  ASSERT_EQ(serial.status, 0) << serial.output;
  // root in a container: OpenMPI asks for these; --oversubscribe: ctest runs other tests beside it
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const auto mpi =
      run_demcal("sweep " + cfg + " -o " + (dir / "mpi").string(), DEMCAL_MPIEXEC " -np 2 --oversubscribe");
  ASSERT_EQ(mpi.status, 0) << mpi.output;
  EXPECT_NE(mpi.output.find("2 processes"), std::string::npos) << mpi.output;
  EXPECT_NE(mpi.output.find("(rank 1)"), std::string::npos) << mpi.output;
  EXPECT_NE(mpi.output.find("(rank 0)"), std::string::npos) << mpi.output;
  EXPECT_NE(mpi.output.find("FAILED"), std::string::npos) << mpi.output;

  const std::string text = slurp(cfg);
  const auto a = by_index((dir / "serial" / "sweep.log.h5").string(), text);
  const auto b = by_index((dir / "mpi" / "sweep.log.h5").string(), text);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (const auto& [i, e] : a) {
    const auto& f = b.at(i);
    EXPECT_EQ(e.x, f.x) << "point " << i;
    EXPECT_EQ(e.seeds, f.seeds) << "point " << i;
    EXPECT_EQ(e.failed, f.failed) << "point " << i;
    ASSERT_EQ(e.values.size(), f.values.size());
    for (std::size_t k = 0; k < e.values.size(); ++k)
      if (!e.failed) {
        EXPECT_EQ(e.values[k], f.values[k]) << "point " << i;  // bit for bit
      }
  }
  // fill_solid_fraction = 0.05 settles below the fill height: a failed evaluation (a value outside
  // the physical range, the way this test failed a point before, is now refused when read)
  EXPECT_TRUE(a.at(1).failed);
  EXPECT_NE(a.at(1).message.find("fill_solid_fraction"), std::string::npos) << a.at(1).message;
  EXPECT_FALSE(a.at(0).failed);
  EXPECT_FALSE(a.at(2).failed);
  EXPECT_GT(a.at(0).values[0], 5.0);
  // the sweep.csv rows agree too, apart from the wall times (last column)
  const auto strip = [](const std::string& csv) {
    std::stringstream in(csv), out;
    for (std::string line; std::getline(in, line);) out << line.substr(0, line.rfind(',')) << "\n";
    return out.str();
  };
  EXPECT_EQ(strip(slurp(dir / "serial" / "sweep.csv")), strip(slurp(dir / "mpi" / "sweep.csv")));
  fs::remove_all(dir);
#endif
}

// Issue 15 item 6: `mpirun -np 2 demcal calibrate` runs the search on both ranks in lockstep, the
// seeds of each candidate spread over them; rank 0's logs equal the one-process logs (parameters,
// seeds, every estimator's angle, bit for bit), and so do result.toml and evaluations.csv.
TEST(MpiCalibrate, TwoRanksWriteTheSameLogsAsOneProcess) {
#if !defined(DEMCAL_TESTS_HAVE_MPI)
  GTEST_SKIP() << "demcal was built without MPI (OpenMPI not found at configure time)";
#else
  if (std::system("command -v " DEMCAL_MPIEXEC " > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "no " DEMCAL_MPIEXEC " on PATH";
  const fs::path dir = demcal::testing::fresh_dir("demcal_mpi_calibrate");
  const std::string cfg = (dir / "fit.toml").string();
  std::ofstream(cfg) << demcal::testing::kTinySecantStudy;
  const auto serial = run_demcal("calibrate " + cfg + " -o " + (dir / "serial").string() + " -q");
  ASSERT_EQ(serial.status, 0) << serial.output;
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const auto mpi =
      run_demcal("calibrate " + cfg + " -o " + (dir / "mpi").string() + " -q", DEMCAL_MPIEXEC " -np 2 --oversubscribe");
  ASSERT_EQ(mpi.status, 0) << mpi.output;
  EXPECT_NE(mpi.output.find("mpirun: 2 processes run the search in lockstep"), std::string::npos) << mpi.output;
  const std::string text = slurp(cfg);
  for (const char* log : {"fit.log.h5", "fit_final.log.h5"}) {
    demcal::io::Hdf5EvaluationLog a((dir / "serial" / log).string(), {"rolling_friction"}, text, true);
    demcal::io::Hdf5EvaluationLog b((dir / "mpi" / log).string(), {"rolling_friction"}, text, true);
    ASSERT_EQ(a.evaluations().size(), b.evaluations().size()) << log;
    ASSERT_GT(a.evaluations().size(), 0u) << log;
    for (std::size_t k = 0; k < a.evaluations().size(); ++k) {
      const auto &e = a.evaluations()[k], &f = b.evaluations()[k];
      EXPECT_EQ(e.x, f.x) << log << " " << k;
      EXPECT_EQ(e.seeds, f.seeds) << log << " " << k;
      EXPECT_EQ(e.values, f.values) << log << " " << k;  // bit for bit
      EXPECT_EQ(e.measurements, f.measurements) << log << " " << k;
    }
  }
  const auto strip = [](const std::string& csv) {  // the wall times (last column) differ
    std::stringstream in(csv), out;
    for (std::string line; std::getline(in, line);) out << line.substr(0, line.rfind(',')) << "\n";
    return out.str();
  };
  EXPECT_EQ(strip(slurp(dir / "serial" / "evaluations.csv")), strip(slurp(dir / "mpi" / "evaluations.csv")));
  EXPECT_EQ(slurp(dir / "serial" / "result.toml"), slurp(dir / "mpi" / "result.toml"));
  EXPECT_TRUE(fs::exists(dir / "mpi" / "fit_pile_side.png"));
  fs::remove_all(dir);
#endif
}

TEST(SensitivityCli, MorrisOnTheTinyCylinderWritesItsTablesAndResumes) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_sensitivity");
  const std::string cfg = (dir / "s.toml").string(), out = (dir / "out").string();
  std::ofstream(cfg) << demcal::testing::kTinyStudyOneSeed << R"([sensitivity]
methods = ["morris"]
trajectories = 3
levels = 4
bootstrap = 200
[[sensitivity.parameter]]
name = "rolling_friction"
lo = 0.05
hi = 0.5
[[sensitivity.parameter]]
name = "friction"
lo = 0.3
hi = 0.6
)";
  const auto r = run_demcal("sensitivity " + cfg + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Morris: 3 trajectories x (2 + 1) = 9 runs"), std::string::npos) << r.output;
  for (const char* f : {"sensitivity.log.h5", "points.csv", "morris.csv", "morris.png", "sensitivity.md"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  // 3 trajectories on 4 levels may not determine a quadratic: then the surface is reported as not
  // fitted (its maths is tested in tests/calib/sensitivity), and its files are not written
  const std::string md = slurp(fs::path(out) / "sensitivity.md");
  EXPECT_NE(md.find("## Quadratic response surface"), std::string::npos) << md;
  EXPECT_EQ(fs::exists(fs::path(out) / "surrogate.csv"), md.find("Not fitted") == std::string::npos);
  // morris.csv: parameter,mu,mu*,ci lo,ci hi,sigma,effects
  std::stringstream m(slurp(fs::path(out) / "morris.csv"));
  std::string line;
  std::getline(m, line);
  std::getline(m, line);
  ASSERT_EQ(line.rfind("rolling_friction,", 0), 0u) << line;
  std::stringstream row(line.substr(line.find(',') + 1));
  double mu = NAN, mu_star = NAN;
  char comma;
  row >> mu >> comma >> mu_star;
  EXPECT_GT(mu, 0.0) << line;  // a higher rolling friction, a steeper pile
  EXPECT_GE(mu_star, std::fabs(mu) - 1e-12);
  EXPECT_NE(md.find("| rolling_friction |"), std::string::npos);
  // one seed per point: no replicate noise to compare with, and the table says so (issue 25)
  EXPECT_NE(slurp(fs::path(out) / "morris.csv").find(",noise_mu_star,noise_threshold,distinguishable\n"),
            std::string::npos);
  EXPECT_NE(md.find("unknown (one seed)"), std::string::npos) << md;

  const auto again = run_demcal("sensitivity " + cfg + " -o " + out);
  EXPECT_EQ(again.status, 2) << again.output;
  const auto resumed = run_demcal("sensitivity " + cfg + " -o " + out + " --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("9 of 9 points from the log"), std::string::npos) << resumed.output;
  EXPECT_NE(resumed.output.find("0 new evaluations"), std::string::npos) << resumed.output;

  std::ofstream(cfg)
      << "[sensitivity]\nmethods = [\"sobol\"]\n[[sensitivity.parameter]]\nname = \"friction\"\nlo = 0.3\nhi = 0.6\n";
  const auto bad = run_demcal("sensitivity " + cfg + " -o " + out + "_bad");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("samples"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

// Issue 17: `[sensitivity] points = "points.csv"`: the user's list of points instead of the Morris
// and Saltelli designs, analysed by the quadratic response surface; a bad list is refused by name.
TEST(SensitivityCli, AListOfPointsIsAnalysedByTheQuadraticSurface) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_sensitivity_points");
  const std::string head = std::string(demcal::testing::kTinyStudyOneSeed) + "[sensitivity]\npoints = \"points.csv\"\n";
  const std::string param = "[[sensitivity.parameter]]\nname = \"rolling_friction\"\nlo = 0.05\nhi = 0.5\n";
  auto refused = [&](const std::string& points, const std::string& extra) {
    std::ofstream(dir / "points.csv") << points;
    std::ofstream(dir / "bad.toml") << head << extra << param;
    return run_demcal("sensitivity " + (dir / "bad.toml").string() + " -o " + (dir / "bad").string());
  };
  const std::string four = "rolling_friction\n0.05\n0.2\n0.35\n0.5\n";
  auto r = refused(four, "methods = [\"morris\"]\n");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("give either points or methods"), std::string::npos) << r.output;
  r = refused("rolling_friction\n0.05\n0.2\n0.35\n0.7\n", "");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("point 4: rolling_friction = 0.7 lies outside"), std::string::npos) << r.output;
  r = refused("rolling_friction\n0.05\n0.2\n0.5\n", "");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("lists 3 points; a quadratic surface in 1 parameters has 3 coefficients"), std::string::npos)
      << r.output;
  r = refused("friction\n0.3\n0.4\n0.5\n0.6\n", "");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("has no column 'rolling_friction'"), std::string::npos) << r.output;

  std::ofstream(dir / "points.csv") << "# four points, unevenly spaced\n" << four;
  std::ofstream(dir / "s.toml") << head << param;
  const std::string out = (dir / "out").string();
  r = run_demcal("sensitivity " + (dir / "s.toml").string() + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("4 listed points"), std::string::npos) << r.output;
  const std::string md = slurp(fs::path(out) / "sensitivity.md");
  EXPECT_NE(md.find("the 4 listed in"), std::string::npos) << md;
  EXPECT_EQ(md.find("## Morris"), std::string::npos) << md;
  EXPECT_NE(md.find("Fitted to all 4 successful points"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(fs::path(out) / "surrogate.csv"));
  EXPECT_FALSE(fs::exists(fs::path(out) / "morris.csv"));
  // points.csv: one row per listed point, in the file's order, design "list"
  std::stringstream rows(slurp(fs::path(out) / "points.csv"));
  std::string line;
  std::getline(rows, line);
  std::vector<double> mu_r;
  while (std::getline(rows, line)) {
    std::stringstream cells(line);
    std::string point, design, u, x;
    std::getline(cells, point, ','), std::getline(cells, design, ','), std::getline(cells, u, ',');
    std::getline(cells, x, ',');
    EXPECT_EQ(design, "list") << line;
    mu_r.push_back(std::stod(x));
  }
  EXPECT_EQ(mu_r, (std::vector<double>{0.05, 0.2, 0.35, 0.5}));
  // --redraw: the same report again from points.csv, nothing run
  const std::string surface = slurp(fs::path(out) / "surrogate.csv");
  fs::remove(fs::path(out) / "surrogate.csv"), fs::remove(fs::path(out) / "sensitivity.log.h5");
  r = run_demcal("sensitivity " + (dir / "s.toml").string() + " -o " + out + " --redraw");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("4 points read back from"), std::string::npos) << r.output;
  EXPECT_EQ(slurp(fs::path(out) / "surrogate.csv"), surface);
  fs::remove_all(dir);
}

TEST(SensitivityCli, SinkholeVoidRatioAgainstThePreparationFriction) {
  // a small sinkhole box (80 x 30 mm, S = 4, a few hundred grains), packing only: the void ratio
  // of the prepared box against the preparation friction; more friction, a looser packing (mu > 0)
  const fs::path dir = demcal::testing::fresh_dir("demcal_sens_sinkhole");
  const std::string cfg = (dir / "case.toml").string(), out = (dir / "out").string();
  std::ofstream(cfg) << R"(
[sinkhole]
width = 0.080
soil_height = 0.030
gate_width = 0.025
scale = 4.0
periodic_y = true
layer_height = 0.030
threads = 1
seed = 5
[sensitivity]
response = "void_ratio"
methods = ["morris"]
trajectories = 2
levels = 2
bootstrap = 0
surrogate = false
set = { prep_rolling_friction = 0.3 }
[[sensitivity.parameter]]
name = "prep_friction"
lo = 0.0
hi = 0.6
)";
  const auto r = run_demcal("sensitivity " + cfg + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("void ratio of the core region"), std::string::npos) << r.output;
  std::stringstream m(slurp(fs::path(out) / "morris.csv"));
  std::string line;
  std::getline(m, line);
  std::getline(m, line);
  ASSERT_EQ(line.rfind("prep_friction,", 0), 0u) << line;
  const double mu = std::stod(line.substr(line.find(',') + 1));
  EXPECT_GT(mu, 0.05) << line;  // frictionless settling packs much denser than mu = 0.6
  EXPECT_TRUE(fs::exists(fs::path(out) / "points" / "point1" / "packing_summary.toml"));
  // a varied parameter that [packing] fits is refused
  std::ofstream(cfg, std::ios::app)
      << "[packing]\ntarget_void_ratio = 0.8\n[[packing.parameter]]\nname = \"prep_friction\"\nlo = 0\nhi = 0.8\n";
  const auto bad = run_demcal("sensitivity " + cfg + " -o " + out + "_bad");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("fitted by [packing]"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

// Issue 13, items 1 and 3: under a file-size limit (a full disk) the sweep stops with the file
// named and a non-zero status, no crash; every finished point keeps its angle (a packing or pile
// that could not be written is a note, not a failed point) and --resume finds them all. A packing
// that cannot be read is made again instead of failing every later point.
TEST(SweepCli, AFullDiskKeepsEveryFinishedPointAndADamagedPackingIsMadeAgain) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_sweep_full");
  const std::string cfg = (dir / "sweep.toml").string();
  std::ofstream(cfg) << demcal::testing::kTinyStudyOneSeed << R"([sweep]
set = { rolling_friction = 0.3 }
[[sweep.axis]]
parameter = "friction"
values = [0.3, 0.5]
)";
  const std::string out = (dir / "out").string();
  const auto full = run_demcal("sweep " + cfg + " -o " + out + " -q", "trap '' XFSZ; ulimit -f 12;");
  EXPECT_NE(full.status, 0) << full.output;
  EXPECT_GE(full.status, 2) << full.output;  // a message and 2 or 3, not a signal (-1)
  EXPECT_LE(full.status, 3) << full.output;
  EXPECT_NE(full.output.find("File too large"), std::string::npos) << full.output;
  EXPECT_EQ(full.output.find("FAILED"), std::string::npos) << full.output;
  const auto resumed = run_demcal("sweep " + cfg + " -o " + out + " -q --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("2 of 2 points from the log"), std::string::npos) << resumed.output;
  // The finished sweep's table and pictures, re-drawn from the log under a 1 KiB limit: the
  // command fails naming a file, and every earlier file stays byte for byte (the PNG was cut to
  // the limit in place before the outputs went through core/replaced_file).
  std::map<std::string, std::string> before;
  for (const char* name : {"sweep.csv", "sweep.png", "sweep.pdf"}) before[name] = slurp(fs::path(out) / name);
  const auto redraw = run_demcal("sweep " + cfg + " -o " + out + " -q --resume", "trap '' XFSZ; ulimit -f 1;");
  EXPECT_GE(redraw.status, 2) << redraw.output;
  EXPECT_LE(redraw.status, 3) << redraw.output;
  EXPECT_NE(redraw.output.find("File too large"), std::string::npos) << redraw.output;
  for (const auto& [name, bytes] : before) {
    EXPECT_FALSE(bytes.empty()) << name;
    EXPECT_EQ(slurp(fs::path(out) / name), bytes) << name << " changed by the failed write";
  }
  for (const auto& p : fs::directory_iterator(out))
    EXPECT_EQ(p.path().filename().string().find(".tmp."), std::string::npos) << p.path() << " left behind";

  // A packing cut short: the next sweep (its own output, the packings copied) makes it again.
  const std::string out2 = (dir / "out2").string();
  const auto made = run_demcal("sweep " + cfg + " -o " + (dir / "made").string() + " -q");
  ASSERT_EQ(made.status, 0) << made.output;
  fs::create_directories(out2 + "/packings");
  int damaged = 0;
  for (const auto& p : fs::directory_iterator(dir / "made" / "packings")) {
    const auto bytes = fs::file_size(p.path());
    fs::copy_file(p.path(), out2 + "/packings/" + p.path().filename().string());
    fs::resize_file(out2 + "/packings/" + p.path().filename().string(), bytes / 2);
    ++damaged;
  }
  ASSERT_EQ(damaged, 1);
  const auto again = run_demcal("sweep " + cfg + " -o " + out2 + " -q");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(again.output.find("FAILED"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("packing unreadable, made again"), std::string::npos) << again.output;
  auto angles = [](const std::string& csv) {  // every column but the wall time (the last)
    std::string kept;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);) kept += line.substr(0, line.rfind(',')) + "\n";
    return kept;
  };
  EXPECT_EQ(angles(slurp(fs::path(out2) / "sweep.csv")), angles(slurp(dir / "made" / "sweep.csv")));
}

// Issue 14, item 6: a study names the contact law of its test; the lifting cylinder runs with
// hertz_mindlin_cdt, and a law it cannot feed (hooke_history: no springs) is refused on reading.
TEST(SweepCli, TheTestNamesItsContactModel) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_sweep_model");
  const std::string sweep =
      "[sweep]\nset = { rolling_friction = 0.3 }\n[[sweep.axis]]\nparameter = \"friction\"\nvalues = [0.4]\n";
  std::string cdt = std::string(demcal::testing::kTinyStudyOneSeed) + sweep;
  cdt.replace(cdt.find("[test]\n"), 7, "[test]\ncontact_model = \"hertz_mindlin_cdt\"\n");
  std::ofstream(dir / "cdt.toml") << cdt;
  const auto r = run_demcal("sweep " + (dir / "cdt.toml").string() + " -o " + (dir / "cdt").string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("FAILED"), std::string::npos) << r.output;
  std::string hooke = cdt;
  hooke.replace(hooke.find("hertz_mindlin_cdt"), 17, "hooke_history");
  std::ofstream(dir / "hooke.toml") << hooke;
  const auto h = run_demcal("sweep " + (dir / "hooke.toml").string() + " -o " + (dir / "hooke").string() + " -q");
  EXPECT_EQ(h.status, 2) << h.output;
  EXPECT_NE(h.output.find("key 'contact_model'"), std::string::npos) << h.output;
}

// `[sweep] points = "points.csv"`: an arbitrary list of points, evaluated in the file's order; the
// same point gives the same bits as in a grid sweep (the points are evaluated alike).
TEST(SweepCli, AListOfPointsFromACsvFileIsSweptInItsOrder) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_sweep_points");
  std::ofstream(dir / "points.csv") << "# two points, not on a grid\nrolling_friction, fill_solid_fraction\n"
                                    << "0.5, 0.8\n0.2, 0.75\n";
  std::ofstream(dir / "list.toml") << demcal::testing::kTinyStudyOneSeed << "[sweep]\npoints = \"points.csv\"\n";
  const auto r = run_demcal("sweep " + (dir / "list.toml").string() + " -o " + (dir / "list").string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("2 points (from "), std::string::npos) << r.output;
  // issue 29 item 5: every point's line gives its particle-steps and their rate, as calibrate's do
  EXPECT_NE(r.output.find(" M particle-steps in "), std::string::npos) << r.output;
  const std::string csv = slurp(dir / "list" / "sweep.csv");
  const auto first = csv.find("\n0.5,0.8,"), second = csv.find("\n0.2,0.75,");
  ASSERT_NE(first, std::string::npos) << csv;
  ASSERT_NE(second, std::string::npos) << csv;
  EXPECT_LT(first, second) << "the file's order is kept";
  EXPECT_TRUE(fs::exists(dir / "list" / "sweep.pdf"));
  // the second point as a one-point grid: the same angle to the last bit
  std::ofstream(dir / "grid.toml") << demcal::testing::kTinyStudyOneSeed
                                   << "[sweep]\nset = { fill_solid_fraction = 0.75 }\n[[sweep.axis]]\n"
                                      "parameter = \"rolling_friction\"\nvalues = [0.2]\n";
  const auto g = run_demcal("sweep " + (dir / "grid.toml").string() + " -o " + (dir / "grid").string() + " -q");
  ASSERT_EQ(g.status, 0) << g.output;
  const std::string gcsv = slurp(dir / "grid" / "sweep.csv");
  const auto cells = [](const std::string& text, const std::string& row_start) {
    std::vector<std::string> out;
    const auto at = text.find("\n" + row_start);
    if (at == std::string::npos) return out;
    std::stringstream line(text.substr(at + 1, text.find('\n', at + 1) - at - 1));
    for (std::string c; std::getline(line, c, ',');) out.push_back(c);
    return out;
  };
  const auto list_row = cells(csv, "0.2,0.75,"), grid_row = cells(gcsv, "0.2,");
  ASSERT_GE(list_row.size(), 3u) << csv;
  ASSERT_GE(grid_row.size(), 2u) << gcsv;
  EXPECT_EQ(list_row[2], grid_row[1]) << "aor_mean_deg of the same point\n" << csv << "\n" << gcsv;

  // --redraw: the table and the pictures again from sweep.csv, nothing run (no log needed)
  fs::remove(dir / "list" / "sweep.png"), fs::remove(dir / "list" / "sweep.pdf"),
      fs::remove(dir / "list" / "sweep.log.h5");
  const auto re = run_demcal("sweep " + (dir / "list.toml").string() + " -o " + (dir / "list").string() + " --redraw");
  ASSERT_EQ(re.status, 0) << re.output;
  EXPECT_NE(re.output.find("2 points read back from"), std::string::npos) << re.output;
  EXPECT_EQ(re.output.find("[1/2]"), std::string::npos) << re.output;
  EXPECT_EQ(slurp(dir / "list" / "sweep.csv"), csv);
  EXPECT_TRUE(fs::exists(dir / "list" / "sweep.png"));
  EXPECT_TRUE(fs::exists(dir / "list" / "sweep.pdf"));
  EXPECT_FALSE(fs::exists(dir / "list" / "sweep.log.h5"));
  // a table of another config is refused by name
  std::ofstream(dir / "points.csv") << "rolling_friction, fill_solid_fraction\n0.5, 0.8\n0.3, 0.75\n";
  const auto other =
      run_demcal("sweep " + (dir / "list.toml").string() + " -o " + (dir / "list").string() + " --redraw");
  EXPECT_EQ(other.status, 2) << other.output;
  EXPECT_NE(other.output.find("sweep.csv: no row for point 2"), std::string::npos) << other.output;
}

// results/lifting_cylinder/size_d20 (made before the angle during the rest was sampled): --redraw
// wrote a sweep_rest.csv holding its header only and said it had written the angle during the rest.
// A table without the series gets no rest files, and the line says why.
TEST(SweepCli, ARedrawOfARunWithoutTheRestSeriesWritesNoRestFiles) {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  const fs::path dir = demcal::testing::fresh_dir("demcal_sweep_redraw_norest");
  fs::copy_file(fs::path(src) / "results/lifting_cylinder/size_d20/sweep.csv", dir / "sweep.csv");
  const auto re = run_demcal("sweep " + (fs::path(src) / "experiments/lifting_cylinder/size_d20.toml").string() +
                             " -o " + dir.string() + " --redraw");
  ASSERT_EQ(re.status, 0) << re.output;
  EXPECT_TRUE(fs::exists(dir / "sweep.png"));
  EXPECT_FALSE(fs::exists(dir / "sweep_rest.csv"));
  EXPECT_FALSE(fs::exists(dir / "sweep_rest.png"));
  EXPECT_NE(re.output.find("no angle during the rest"), std::string::npos) << re.output;
}

TEST(SweepCli, ABadPointListIsRefusedNamingTheFileLineAndColumn) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_sweep_points_bad");
  const auto refused = [&](const std::string& points, const std::string& extra = "") {
    std::ofstream(dir / "points.csv") << points;
    std::ofstream(dir / "s.toml") << demcal::testing::kTinyStudyOneSeed << "[sweep]\npoints = \"points.csv\"\n"
                                  << extra;
    const auto r = run_demcal("sweep " + (dir / "s.toml").string() + " -o " + (dir / "out").string() + " -q");
    EXPECT_EQ(r.status, 2) << r.output;
    return r.output;
  };
  EXPECT_NE(refused("rolling_friction\n-0.2\n")
                .find("points.csv, line 2, column rolling_friction: value -0.2 is "
                      "outside the physical range"),
            std::string::npos);
  EXPECT_NE(refused("rolling_fricton\n0.2\n").find("line 1: column 'rolling_fricton'"), std::string::npos);
  EXPECT_NE(refused("rolling_friction,friction\n0.2\n").find("line 2: 1 values for the 2 columns"), std::string::npos);
  EXPECT_NE(refused("rolling_friction\nabc\n").find("'abc' is not a number"), std::string::npos);
  EXPECT_NE(refused("# nothing\n").find("no points"), std::string::npos);
  EXPECT_NE(refused("rolling_friction\n0.2\n", "[[sweep.axis]]\nparameter = \"friction\"\nvalues = [0.4]\n")
                .find("either points or [[sweep.axis]]"),
            std::string::npos);
  fs::remove(dir / "points.csv");
  std::ofstream(dir / "s.toml") << demcal::testing::kTinyStudyOneSeed << "[sweep]\npoints = \"points.csv\"\n";
  const auto r = run_demcal("sweep " + (dir / "s.toml").string() + " -o " + (dir / "out").string() + " -q");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("cannot read the point list"), std::string::npos) << r.output;
}

// Issue 25: a sweep point is an ensemble (`realisations = 3`: seeds 1, 2, 3); sweep.csv gives
// the 95 % interval of the mean of the chosen estimator, and every measurement (each estimator)
// with its mean, standard error, interval and per-seed values, checked here by hand; --redraw
// writes the same table from it.
TEST(SweepCli, EveryPointGivesTheMeanStandardErrorAndIntervalOfEveryMeasurement) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_sweep_ensemble");
  std::ofstream(dir / "s.toml") << demcal::testing::kTinyTestTable
                                << "[evaluation]\nrealisations = 3\n[sweep]\n[[sweep.axis]]\n"
                                   "parameter = \"rolling_friction\"\nvalues = [0.3]\n";
  const std::string out = (dir / "out").string();
  const auto r = run_demcal("sweep " + (dir / "s.toml").string() + " -o " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const demcal::io::CsvTable t = demcal::io::read_csv_table(out + "/sweep.csv");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.at(0, "seeds"), 3);
  const double t2 = 4.302653;  // t_{0.975, 2}
  for (const std::string m : {"aor", "aor_silhouette_deg", "aor_profile_deg", "aor_cone_deg"}) {
    std::vector<double> v;
    for (int s = 1; s <= 3; ++s) v.push_back(t.at(0, m + "_seed" + std::to_string(s)));
    const double mean = (v[0] + v[1] + v[2]) / 3;
    double q = 0;
    for (double x : v) q += (x - mean) * (x - mean);
    const double se = std::sqrt(q / 2 / 3);
    EXPECT_GT(se, 0) << m << ": three packings differ";
    const std::string lo = m == "aor" ? "aor_ci95_lo_deg" : m + "_ci95_lo",
                      hi = m == "aor" ? "aor_ci95_hi_deg" : m + "_ci95_hi";
    EXPECT_NEAR(t.at(0, lo), mean - t2 * se, 1e-5) << m;
    EXPECT_NEAR(t.at(0, hi), mean + t2 * se, 1e-5) << m;
    if (m != "aor") {
      EXPECT_NEAR(t.at(0, m + "_mean"), mean, 1e-12) << m;
      EXPECT_NEAR(t.at(0, m + "_standard_error"), se, 1e-12) << m;
    }
  }
  // the study's estimator (silhouette) is the one of the aor_* columns
  EXPECT_EQ(t.at(0, "aor_mean_deg"), t.at(0, "aor_silhouette_deg_mean"));
  EXPECT_EQ(t.columns.back(), "wall_seconds");
  // the angle during the rest, a time series as a band: at each sample time (every 0.05 s after the
  // cylinder was removed) the mean of the seeds' angles and its 95 % interval, a seed whose pile
  // came to rest sooner holding its last angle; the series ends at the pile's final angle
  const demcal::io::CsvTable rest = demcal::io::read_csv_table(out + "/sweep_rest.csv");
  ASSERT_GE(rest.rows.size(), 3u);
  EXPECT_TRUE(fs::exists(fs::path(out) / "sweep_rest.png"));
  std::vector<double> last(3, NAN);
  for (std::size_t k = 0; k < rest.rows.size(); ++k) {
    EXPECT_NEAR(rest.at(k, "t_after_removal_s"), 0.05 * static_cast<double>(k), 1e-12);
    for (int s = 1; s <= 3; ++s)
      if (const double x = t.at(0, "rest_aor_deg." + std::to_string(k) + "_seed" + std::to_string(s)); std::isfinite(x))
        last[s - 1] = x;
    const double mean = (last[0] + last[1] + last[2]) / 3;
    double q = 0;
    for (double x : last) q += (x - mean) * (x - mean);
    const double se = std::sqrt(q / 2 / 3);
    EXPECT_EQ(rest.at(k, "realisations"), 3);
    EXPECT_NEAR(rest.at(k, "aor_mean_deg"), mean, 1e-9) << k;
    EXPECT_NEAR(rest.at(k, "aor_ci95_lo_deg"), mean - t2 * se, 1e-5) << k;
    EXPECT_NEAR(rest.at(k, "aor_ci95_hi_deg"), mean + t2 * se, 1e-5) << k;
  }
  for (int s = 1; s <= 3; ++s)  // at rest (rms speed below 1 mm/s) the pile moves little in 0.05 s
    EXPECT_NEAR(last[s - 1], t.at(0, "aor_silhouette_deg_seed" + std::to_string(s)), 0.5) << "seed " << s;
  const std::string csv = slurp(fs::path(out) / "sweep.csv");
  const auto re = run_demcal("sweep " + (dir / "s.toml").string() + " -o " + out + " --redraw");
  ASSERT_EQ(re.status, 0) << re.output;
  EXPECT_EQ(slurp(fs::path(out) / "sweep.csv"), csv);
  fs::remove_all(dir);
}
