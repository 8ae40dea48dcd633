// SPDX-License-Identifier: GPL-3.0-or-later
// The PIV twin experiment at CI size, through the command line: a small sinkhole box with a known
// rolling friction (0.3) is drained and its front view rendered (demcal run with [render]); demcal
// piv measures the displacement fields on the frames; demcal calibrate fits mu_r to them from
// mu_r = 0.05 and must recover the known value. Full-size version: experiments/piv_twin/.
#include <gtest/gtest.h>

#include <cmath>

#include <sstream>

#include <map>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <toml++/toml.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

const char* kBox = R"(
[sinkhole]
width = 0.060
soil_height = 0.030
gate_width = 0.020
periodic_y = true
layer_height = 0.030
friction = 0.4
rolling_friction = 0.3
prep_friction = 0.3
prep_rolling_friction = 0.3
max_drain_time = 0.031
threads = 1
seed = 77
)";

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST(PivTwin, CalibrationRecoversTheRollingFrictionOfRenderedImages) {
  const fs::path d = fs::temp_directory_path() / ("demcal_twin_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string D = d.string();
  // 1. truth with frames every 10 ms (0.2 mm per pixel: 300 x 165 px)
  write(d / "truth.toml", std::string(kBox) + R"(
[render]
times = [0.0, 0.01, 0.02, 0.03]
px_per_m = 5000.0
window = [-0.030, 0.030, 0.0, 0.033]
[output]
directory = ")" + D + R"(/truth"
)");
  // 2. PIV: origin (x = 0, z = 0) at pixel (150, 165)
  write(d / "piv.toml", R"(
[images]
files = ["truth/frames/frame_000.png", "truth/frames/frame_001.png", "truth/frames/frame_002.png", "truth/frames/frame_003.png"]
frame_rate = 100.0
[scale]
m_per_px = 2e-4
origin = [150.0, 165.0]
[roi]
rect = [22, 30, 278, 144]
[piv]
subset = 41
step = 10
seed = [40.0, 90.0]
cc_valid = 0.8
cc_min = 0.9
[output]
directory = ")" + D + R"(/piv"
)");
  // 3. calibrate mu_r from 0.05
  write(d / "calibrate.toml", std::string(kBox) + R"(
[calibrate]
measured = ["piv/frame_0001.csv", "piv/frame_0002.csv", "piv/frame_0003.csv"]
times = [0.01, 0.02, 0.03]
window = 0.0082
packing = "truth/packing.h5"
initial_step = 0.1
max_evaluations = 10
xtol = 0.005
[[calibrate.parameter]]
name = "rolling_friction"
lo = 0.0
hi = 0.8
initial = 0.05
[output]
directory = ")" + D + R"(/calibrate"
)");
  const std::string exe = DEMCAL_EXE;
  ASSERT_EQ(std::system((exe + " run " + D + "/truth.toml -q > " + D + "/truth.log 2>&1").c_str()), 0);
  ASSERT_EQ(std::system((exe + " piv " + D + "/piv.toml > " + D + "/piv.log 2>&1").c_str()), 0);
  ASSERT_EQ(std::system((exe + " calibrate " + D + "/calibrate.toml > " + D + "/calibrate.log 2>&1").c_str()), 0);
  const toml::table r = toml::parse_file(D + "/calibrate/result.toml");
  const double mu_r = r["rolling_friction"].value_or(-1.0);
  std::printf("twin: recovered mu_r = %.4f (truth 0.3) in %lld evaluations, misfit %.4f\n", mu_r,
              r["evaluations"].value_or(0LL), r["best_misfit"].value_or(-1.0));
  EXPECT_NEAR(mu_r, 0.3, 0.05);

  // issue 16: the same fields fitted by candidates on packings of their own (seeds 1-6, not the
  // truth's 77; six, since the lab realisation's spread is measured from their own answers: with
  // three, t(2) = 4.3 made the interval the whole range), compared as an ensemble mean, by the engine's grid fit: the
  // truth lies inside the reported interval, and the interval is narrower than the search range.
  std::string box = kBox;
  box.replace(box.find("[sinkhole]"), 10, "[experiment.sinkhole]");
  box.replace(box.find("seed = 77\n"), 10, "");
  box.replace(box.find("threads = 1\n"), 12, "");  // [evaluation] threads_per_run (1) in a study
  write(d / "independent.toml", box + R"(
[evaluation]
seeds = [1, 2, 3, 4, 5, 6]
[[objective]]
kind = "piv_field"
experiment = "sinkhole"
measured = ["piv/frame_0001.csv", "piv/frame_0002.csv", "piv/frame_0003.csv"]
times = [0.01, 0.02, 0.03]
window = 0.0082
[calibration]
grid_points = 5
max_evaluations = 8
[[parameter]]
name = "rolling_friction"
lo = 0.0
hi = 0.8
[output]
directory = ")" + D + R"(/independent"
known_value = 0.3
)");
  ASSERT_EQ(std::system((exe + " calibrate " + D + "/independent.toml > " + D + "/independent.log 2>&1").c_str()), 0)
      << D + "/independent.log";
  const toml::table q = toml::parse_file(D + "/independent/result.toml");
  const toml::array* ci = q["rolling_friction_ci95"].as_array();
  ASSERT_NE(ci, nullptr);
  const double lo = ci->get(0)->value_or(NAN), hi = ci->get(1)->value_or(NAN);
  std::printf("twin, independent packings: mu_r = %.4f, 95 %% interval [%.4f, %.4f], identified %d\n",
              q["rolling_friction"].value_or(-1.0), lo, hi, q["identified"].value_or(false));
  EXPECT_LE(lo, 0.3);
  EXPECT_GE(hi, 0.3);
  EXPECT_LT(hi - lo, 0.8);
  EXPECT_EQ(q["known_value"].value_or(-1.0), 0.3);
  EXPECT_EQ(q["known_value_inside"].value_or(false), lo <= 0.3 && 0.3 <= hi);
  // issue 26: the lab's frames are one realisation (seed 77, which no candidate drains); the interval
  // counts its spread, measured from the six seeds each fitted alone, and holds the simulations'
  // own interval
  const toml::array* seed_answers = q["seed_answers"].as_array();
  ASSERT_NE(seed_answers, nullptr);
  EXPECT_EQ(seed_answers->size(), 6u);
  EXPECT_GT(q["lab_half_width"].value_or(0.0), 0.0);
  EXPECT_EQ(q["lab_realisations"].value_or(0LL), 1);
  const toml::array* sim = q["rolling_friction_simulation_ci95"].as_array();
  ASSERT_NE(sim, nullptr);
  EXPECT_LE(lo, sim->get(0)->value_or(NAN));
  EXPECT_GE(hi, sim->get(1)->value_or(NAN));
  EXPECT_LT(r["best_misfit"].value_or(1.0), 0.05);

  // the same misfit as a sensitivity response: Morris over mu_r on a 2-level grid (0 and the
  // truth 0.3, every trajectory steps between them); the truth has the smaller misfit. (A 4-level
  // grid on [0, 0.6] sampled only 0.2 and 0.6 here, 0.1 and 0.3 from the truth, whose misfits
  // differ by less than the realisation noise: the misfit is flat above the truth.)
  std::ofstream(D + "/calibrate.toml", std::ios::app)
      << "[sensitivity]\nresponse = \"piv_misfit\"\ntrajectories = 2\nlevels = 2\nbootstrap = 0\nsurrogate = false\n"
         "[[sensitivity.parameter]]\nname = \"rolling_friction\"\nlo = 0.0\nhi = 0.3\n";
  ASSERT_EQ(
      std::system((exe + " sensitivity " + D + "/calibrate.toml -o " + D + "/sens > " + D + "/sens.log 2>&1").c_str()),
      0)
      << D + "/sens.log";
  std::ifstream pts(D + "/sens/points.csv");
  std::string line;
  std::getline(pts, line);  // point,design,u_rolling_friction,rolling_friction,value_seed...,response,failed,wall
  double best_x = NAN, best = INFINITY;
  std::map<double, double> misfit_at;
  while (std::getline(pts, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    ASSERT_GE(c.size(), 7u) << line;
    const double x = std::stod(c[3]), m = std::stod(c[5]);
    misfit_at[x] = m;
    if (m < best) best = m, best_x = x;
  }
  ASSERT_GE(misfit_at.size(), 2u);
  double nearest = NAN;
  for (const auto& [x, m] : misfit_at)
    if (std::isnan(nearest) || std::fabs(x - 0.3) < std::fabs(nearest - 0.3)) nearest = x;
  std::printf("twin sensitivity: misfit by mu_r:");
  for (const auto& [x, m] : misfit_at) std::printf(" %.2f -> %.4f;", x, m);
  std::printf("\n");
  EXPECT_EQ(best_x, nearest);
  fs::remove_all(d);
}
