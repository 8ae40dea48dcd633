// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 13, items 7-11: bad inputs that crashed (uncaught exceptions, segfaults, bad_alloc) or
// were silently accepted now end with a message naming what was wrong and exit status 2. Each case
// is a config or command line; the table says the status and a part of the message expected.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/run_demcal.hpp"
#include "support/tiny_cylinder.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;

namespace {

std::string source_dir() {
  const char* s = std::getenv("DEMCAL_SOURCE_DIR");
  return s ? s : ".";
}

std::string read(const std::string& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

struct Case {
  std::string name, command, message;
  int status = 2;
};

}  // namespace

TEST(BadInputCli, EveryOneEndsWithAMessageAndStatus2) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_bad_input");
  const std::string scene = read(source_dir() + "/tests/fixtures/tiny_trapdoor.toml");
  const std::string study =
      std::string(demcal::testing::kTinyStudyOneSeed) +
      "[sweep]\nset = { rolling_friction = 0.3 }\n[[sweep.axis]]\nparameter = \"friction\"\nvalues = [0.3]\n";
  const std::string twin = read(source_dir() + "/experiments/piv_twin/calibrate.toml");
  auto file = [&](const std::string& name, const std::string& text) {
    const std::string p = (dir / name).string();
    std::ofstream(p) << text;
    return p;
  };
  std::string big_axes = "[sweep]\n";
  for (const char* p : {"friction", "rolling_friction", "restitution"}) {
    big_axes += std::string("[[sweep.axis]]\nparameter = \"") + p + "\"\nvalues = [";
    for (int k = 0; k < 2000; ++k) big_axes += (k ? ", " : "") + std::to_string(0.1 + 1e-4 * k);
    big_axes += "]\n";
  }
  fs::create_symlink("/dev/zero", dir / "zero.toml");
  file("a_file", "not a directory");
  const std::vector<Case> cases = {
      {"config file missing", "calibrate " + (dir / "missing.toml").string(), "File does not exist"},
      {"config is a directory", "run " + dir.string(), "is actually a directory"},
      {"unknown option", "sweep --no-such-flag " + file("t0.toml", study), "--no-such-flag"},
      {"output path is a file", "run " + file("s1.toml", scene) + " -o " + (dir / "a_file").string(),
       "output directory"},
      {"stage duration inf", "run " + file("s2.toml", replaced(scene, "duration = 0.05", "duration = inf")),
       "is not a finite number"},
      {"snapshot_interval inf",
       "run " + file("s3.toml", replaced(scene, "snapshot_interval = 0.01", "snapshot_interval = inf")),
       "is not a finite number"},
      {"gravity nan",
       "run " + file("s4.toml", replaced(scene, "gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, nan, -9.81]")),
       "is not a finite number"},
      {"periodic as numbers",
       "run " + file("s5.toml", replaced(scene, "hi = [0.051, 0.0085, 0.100]\n",
                                         "hi = [0.051, 0.0085, 0.100]\nperiodic = [1, 0, 0]\n")),
       "booleans"},
      {"huge solid_volume", "run " + file("s6.toml", replaced(scene, "solid_volume = 2.0e-6", "solid_volume = 1e6")),
       "is more than the region"},
      {"config is /dev/zero", "run " + (dir / "zero.toml").string(), "not a regular file"},
      {"bench skin 0", "bench --skin 0 --steps 1", "the skin must be a length in metres > 0, not '0'"},
      {"bench skin nan", "bench --skin nan --steps 1", "the skin must be a length in metres > 0, not 'nan'"},
      {"lift_speed inf", "sweep " + file("t1.toml", replaced(study, "lift_speed = 0.05", "lift_speed = inf")),
       "is not a finite number"},
      {"seeds as a string", "sweep " + file("t2.toml", replaced(study, "seeds = [1]", "seeds = \"1\"")),
       "expected an array of integers"},
      {"seed 1e30", "sweep " + file("t3.toml", replaced(study, "seeds = [1]", "seeds = [1e30]")), "must be an integer"},
      {"sweep of 8e9 points", "sweep " + file("t4.toml", std::string(demcal::testing::kTinyStudyOneSeed) + big_axes),
       "more than the 1,000,000"},
      {"measured as a number",
       "calibrate " + file("c1.toml", replaced(twin,
                                               twin.substr(twin.find("measured = ["),
                                                           twin.find("]\ntimes") + 1 - twin.find("measured = [")),
                                               "measured = 5")),
       "expected an array of strings"},
      {"measured as a string",
       "calibrate " + file("c2.toml", replaced(twin,
                                               twin.substr(twin.find("measured = ["),
                                                           twin.find("]\ntimes") + 1 - twin.find("measured = [")),
                                               "measured = \"a.csv\"")),
       "expected an array of strings"},
  };
  for (const Case& c : cases) {
    const auto r = run_demcal(c.command);
    EXPECT_EQ(r.status, c.status) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.name << ": " << r.output;
    const auto at = r.output.rfind("demcal:");
    std::printf("%-24s exit %d: %s", c.name.c_str(), r.status,
                r.output.substr(at == std::string::npos ? 0 : at).c_str());
  }
  // `demcal aor` on a real checkpoint with a NaN axis point (it segfaulted)
  const std::string run_dir = (dir / "run").string();
  ASSERT_EQ(run_demcal("run " + file("s0.toml", scene) + " -o " + run_dir + " -t 1 -q").status, 0);
  const auto aor = run_demcal("aor " + run_dir + "/checkpoint.h5 --axis nan nan nan");
  EXPECT_EQ(aor.status, 2) << aor.output;
  EXPECT_NE(aor.output.find("axis point must be finite"), std::string::npos) << aor.output;
  // issue 30 item 17: -t 100000 died with SIGSEGV in the OpenMP runtime; the run is bounded to the
  // machine's cores, with a note
  const auto many = run_demcal("run " + file("s1.toml", scene) + " -o " + run_dir + "_many -t 100000 -q");
  EXPECT_EQ(many.status, 0) << many.output;
  EXPECT_NE(many.output.find("exceeds this machine's"), std::string::npos) << many.output;
  // issue 30 item 12: a checkpoint without a pile printed an angle of -40 deg and exit status 0
  const auto no_pile = run_demcal("aor " + run_dir + "/checkpoint.h5");
  EXPECT_EQ(no_pile.status, 2) << no_pile.output;
  EXPECT_NE(no_pile.output.find("no pile found"), std::string::npos) << no_pile.output;
}

namespace {

// Writes `text` to dir/name; returns its path.
std::string write_file(const fs::path& dir, const std::string& name, const std::string& text) {
  const std::string p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}

// Each case ends with its status and a message holding its text.
void expect_refused(const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    const auto r = run_demcal(c.command);
    EXPECT_EQ(r.status, c.status) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.name << ": " << r.output;
  }
}

}  // namespace

namespace {

// A speckle image (binary PGM), its pattern shifted by `dx` pixels to the right.
void write_speckle(const fs::path& path, int dx) {
  const int n = 96;
  std::ofstream f(path, std::ios::binary);
  f << "P5\n" << n << " " << n << "\n255\n";
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const unsigned h = static_cast<unsigned>((x - dx + 1000) * 73856093u) ^ static_cast<unsigned>(y * 19349663u);
      f.put(static_cast<char>(h * 2654435761u >> 24));
    }
}

}  // namespace

// Issue 30 item 17: with a file-size limit (SIGXFSZ ignored, as a shell's `ulimit -f` leaves it),
// `demcal piv` printed its output error and then died with SIGSEGV at exit, inside HDF5's clean-up
// of the grid file whose write had failed. It ends with the output error and status 3.
TEST(BadInputCli, APivRunPastAFileSizeLimitEndsWithItsOutputError) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_piv_fsize");
  write_speckle(dir / "a.pgm", 0);
  write_speckle(dir / "b.pgm", 2);
  std::ofstream(dir / "p.toml") << "[images]\nfiles = [\"" << (dir / "a.pgm").string() << "\", \""
                                << (dir / "b.pgm").string() << "\"]\n[piv]\nsubset = 21\nstep = 4\n";
  const std::string cmd = "piv " + (dir / "p.toml").string() + " -o " + (dir / "F").string();
  ASSERT_EQ(run_demcal(cmd).status, 0) << "the images correlate";
  fs::remove_all(dir / "F");
  const auto r = run_demcal(cmd, "trap '' XFSZ; ulimit -f 8;");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("output error"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// Issue 30 item 19: work that would hang a run or flood the disk is refused when the file is read,
// naming the key and the limit (docs/inputs.md, "Limits"), instead of being found out hours later.
TEST(BadInputCli, WorkThatWouldHangOrFloodIsRefusedWhenRead) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_limits");
  const std::string scene = read(source_dir() + "/tests/fixtures/tiny_trapdoor.toml");
  const auto file = [&](const std::string& name, const std::string& text) { return write_file(dir, name, text); };
  std::string stages;
  for (int k = 0; k < 10001; ++k)
    stages += "[[stage]]\nname = \"s" + std::to_string(k) + "\"\naction = \"run\"\nduration = 0.0\n";
  {
    std::ofstream points(dir / "points.csv");
    points << "rolling_friction\n";
    for (int k = 0; k <= 1'000'000; ++k) points << "0.3\n";
  }
  const std::string study = std::string(demcal::testing::kTinyStudyOneSeed);
  const std::vector<Case> cases = {
      {"rayleigh_fraction 1e-6",
       "run " + file("r1.toml", replaced(scene, "rayleigh_fraction = 0.2 ", "rayleigh_fraction = 1e-6 ")),
       "key 'rayleigh_fraction': value 1e-06 is out of range [0.01, 0.5]"},
      {"a settle that cannot end",
       "run " + file("r2.toml", replaced(scene, "rest_velocity = 2e-4", "rest_velocity = 0")),
       "key 'rest_velocity': 0 never ends a settle before max_time"},
      {"1e11 snapshots",
       "run " + file("r3.toml", replaced(scene, "snapshot_interval = 0.01", "snapshot_interval = 1e-12")),
       "more than the 100000 a run may write"},
      {"10,001 more stages", "run " + file("r4.toml", replaced(scene, "[output]", stages + "[output]")),
       "more than the 10000 a scene may hold"},
      // a settle of max_time = 1e4 s: about 2e12 particle-steps (it was read and run)
      {"a settle of 1e4 s",
       "run " + file("r5.toml", replaced(replaced(scene, "max_time = 0.05", "max_time = 1e4"),
                                         "snapshot_interval = 0.01", "snapshot_interval = 1")),
       "particle-steps (about"},
      {"test rayleigh_fraction 1e-6",
       "sweep " + file("t1.toml", std::string(demcal::testing::kTinyTestTable) +
                                      "rayleigh_fraction = 1e-6\n[sweep]\n[[sweep.axis]]\nparameter = "
                                      "\"friction\"\nvalues = [0.3]\n"),
       "outside the physical range [0.01, 0.5] of rayleigh_fraction"},
      // item 20: inputs in range that gave an angle of 0.00 deg, angles of a lift that never ended,
      // or a lift of an unsettled fill, all with failed = 0
      {"test density 1e-300",
       "sweep " +
           file("t4.toml", std::string(demcal::testing::kTinyTestTable) +
                               "density = 1e-300\n[sweep]\n[[sweep.axis]]\nparameter = \"friction\"\nvalues = [0.3]\n"),
       "outside the physical range [1, 100000] kg/m^3 of density"},
      {"test lift_speed 1e-300",
       "sweep " + file("t5.toml", replaced(std::string(demcal::testing::kTinyTestTable), "lift_speed = 0.05",
                                           "lift_speed = 1e-300") +
                                      "[sweep]\n[[sweep.axis]]\nparameter = \"friction\"\nvalues = [0.3]\n"),
       "outside the physical range [0.0001, 10] m/s of lift_speed"},
      {"test max_settle_time 1e-300",
       "sweep " + file("t6.toml", std::string(demcal::testing::kTinyTestTable) +
                                      "max_settle_time = 1e-300\n[sweep]\n[[sweep.axis]]\nparameter = "
                                      "\"friction\"\nvalues = [0.3]\n"),
       "outside the physical range [0.01, 10000] s of max_settle_time"},
      {"a list of 1,000,001 points",
       "sweep " + file("t2.toml", study + "[sweep]\npoints = \"" + (dir / "points.csv").string() + "\"\n"),
       "more than the 1000000 points a study may evaluate"},
      {"Sobol with 30 M runs",
       "sensitivity " + file("t3.toml", study + "[sensitivity]\nmethods = [\"sobol\"]\nsamples = 10000000\n"
                                                "[[sensitivity.parameter]]\nname = \"friction\"\nlo = 0.2\nhi = 0.6\n"),
       "Sobol N (k + 2) = 3e+07), more than the 1000000 a study may evaluate"},
  };
  expect_refused(cases);
  fs::remove_all(dir);
}

// Issue 30 item 20: scenes that made no sense ran silently; each is refused naming the key.
TEST(BadInputCli, APlateOutsideTheDomainAlongItsNormalOrWithAHoleOffItIsRefused) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_plates");
  const std::string scene = read(source_dir() + "/tests/fixtures/tiny_trapdoor.toml");
  const auto file = [&](const std::string& name, const std::string& text) { return write_file(dir, name, text); };
  const auto plate = [](const std::string& center, const std::string& axis_u) {
    return "[[wall]]\nname = \"extra\"\ntype = \"plate\"\nmaterial = \"acrylic\"\ncenter = " + center +
           "\nnormal = [0.0, 0.0, 1.0]\naxis_u = " + axis_u +
           "\nhalf_u = 0.01\nhalf_v = 0.01\n[[wall]]\nname = \"sides\"";
  };
  const std::string sides = "[[wall]]\nname = \"sides\"";
  const std::vector<Case> cases = {
      {"a plate 5 m away",
       "run " + file("p1.toml", replaced(scene, sides, plate("[5.0, 0.0, 0.0]", "[1.0, 0.0, 0.0]"))),
       "[[wall]] #1, key 'center': the plate lies wholly outside the domain"},
      {"axis_u along the normal",
       "run " + file("p2.toml", replaced(scene, sides, plate("[0.0, 0.0, 0.05]", "[0.0, 0.0, 1.0]"))),
       "key 'axis_u': lies along the normal"},
      {"a hole off its plate",
       "run " + file("p3.toml", replaced(scene, "hole = { center_u = 0.0", "hole = { center_u = 0.5")),
       ".hole, key 'center_u': the hole lies outside its plate"},
  };
  expect_refused(cases);
  fs::remove_all(dir);
}
