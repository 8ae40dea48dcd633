// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal calibrate` and `demcal sweep` end to end on the tiny cylinder (20 mm, ~300 spheres):
// outputs written, a second start refused without --resume, a resumed run answered from the log,
// and a bad config reported with exit status 2.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <limits>
#include <sstream>

#include "engine/study_config.hpp"
#include "io/evaluation_log.hpp"
#include "io/toml_reader.hpp"
#include "support/run_demcal.hpp"
#include "support/tiny_cylinder.hpp"

namespace fs = std::filesystem;

namespace {

using demcal::testing::Ran;
using demcal::testing::run_demcal;

const char* kTiny = R"(
[test]
diameter = 0.020
fill_height = 0.015
lift_speed = 0.05
friction = 0.4
prep_friction = 0.4
prep_rolling_friction = 0.3
[evaluation]
seeds = [1, 2]
[calibration]
algorithm = "cobyla"
max_evaluations = 3
tolerance_deg = 0.1
target_aor = 26.0
[[parameter]]
name = "rolling_friction"
lo = 0.0
hi = 1.0
initial = 0.2
[sweep]
[[sweep.axis]]
parameter = "rolling_friction"
values = [0.2]
)";

}  // namespace

TEST(StudyConfig, EmbeddedDefaultIsTheMuRCalibration) {
  const auto c =
      demcal::engine::load_study_text(demcal::engine::default_study_text(), demcal::engine::kDefaultStudySource);
  ASSERT_EQ(c.stages.size(), 1u);
  EXPECT_EQ(c.stages[0].fit, std::vector<std::string>{"rolling_friction"});
  EXPECT_DOUBLE_EQ(c.stages[0].target_aor, 29.0);
  EXPECT_DOUBLE_EQ(c.test.friction, 0.4);
}

TEST(CalibrateCli, TinyCalibrationWritesItsOutputsAndResumesFromTheLog) {
  const fs::path dir = fs::temp_directory_path() / "demcal_cli_calibrate";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cfg = (dir / "tiny.toml").string(), out = (dir / "out").string();
  std::ofstream(cfg) << kTiny;

  const Ran first = run_demcal("calibrate " + cfg + " -o " + out + " -q");
  ASSERT_EQ(first.status, 0) << first.output;
  EXPECT_NE(first.output.find("[1/3]"), std::string::npos) << first.output;
  EXPECT_NE(first.output.find("best: rolling_friction="), std::string::npos);
  // issue 29 item 5: each evaluation's particle-steps, logged per seed, and its rate on its line
  EXPECT_NE(first.output.find(" M particle-steps in "), std::string::npos) << first.output;
  {
    std::ifstream in(cfg);
    std::stringstream text;
    text << in.rdbuf();
    const demcal::io::Hdf5EvaluationLog log((fs::path(out) / "fit.log.h5").string(), {"rolling_friction"}, text.str(),
                                            true);
    ASSERT_FALSE(log.evaluations().empty());
    for (const auto& e : log.evaluations()) {
      // the engine's key, <experiment>.<measurement> (issue 25: the stages evaluate through it)
      const auto it = e.measurements.find("lifting_cylinder.particle_steps");
      ASSERT_NE(it, e.measurements.end());
      ASSERT_EQ(it->second.size(), e.seeds.size());
      for (double v : it->second) EXPECT_GT(v, 1e5);  // ~300 spheres over tens of thousands of steps
    }
  }
  for (const char* f : {"fit.log.h5", "fit_aor.png", "fit_objective.png", "fit_pile_side.png", "fit_final_pile.h5",
                        "fit_final_pile.xdmf", "result.toml", "evaluations.csv"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  std::ifstream result(fs::path(out) / "result.toml");
  std::stringstream rs;
  rs << result.rdbuf();
  EXPECT_NE(rs.str().find("rolling_friction = "), std::string::npos) << rs.str();
  EXPECT_NE(rs.str().find("aor_standard_error = "), std::string::npos);
  // issue 15: the fitted value with its 95 % interval (inverse prediction), the estimator, and
  // every estimator's angle per seed in evaluations.csv
  const toml::table rt = toml::parse(rs.str());
  const toml::array* ci = rt["fit"]["rolling_friction_ci95"].as_array();
  ASSERT_NE(ci, nullptr) << rs.str();
  ASSERT_EQ(ci->size(), 2u);
  EXPECT_LE(ci->get(0)->value_or(2.0), ci->get(1)->value_or(-1.0));
  EXPECT_EQ(rt["fit"]["estimator"].value_or(std::string()), "silhouette");
  std::ifstream csv(fs::path(out) / "evaluations.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find("aor_silhouette_deg,aor_profile_deg,aor_cone_deg"), std::string::npos) << header;

  const Ran again = run_demcal("calibrate " + cfg + " -o " + out + " -q");
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.output.find("--resume"), std::string::npos) << again.output;

  const Ran resumed = run_demcal("calibrate " + cfg + " -o " + out + " -q --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("[1/3] (from log)"), std::string::npos) << resumed.output;
  EXPECT_FALSE(fs::exists(fs::path(out) / "evaluations.csv.before-resume"));

  // issue 30 item 18: a refused resume changes nothing (it deleted evaluations.csv): a changed
  // target, then a damaged log (cut in half)
  const auto slurp = [](const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  const std::string table = slurp(fs::path(out) / "evaluations.csv");
  ASSERT_FALSE(table.empty());
  std::string changed = kTiny;
  changed.replace(changed.find("target_aor = 26.0"), 17, "target_aor = 27.0");
  const std::string cfg2 = (dir / "changed.toml").string();
  std::ofstream(cfg2) << changed;
  const Ran refused = run_demcal("calibrate " + cfg2 + " -o " + out + " -q --resume");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_EQ(slurp(fs::path(out) / "evaluations.csv"), table);
  fs::resize_file(fs::path(out) / "fit.log.h5", fs::file_size(fs::path(out) / "fit.log.h5") / 2);
  const Ran damaged = run_demcal("calibrate " + cfg + " -o " + out + " -q --resume");
  EXPECT_NE(damaged.status, 0) << damaged.output;
  EXPECT_EQ(slurp(fs::path(out) / "evaluations.csv"), table);

  std::ofstream(cfg) << "[test]\nfriction = 0.5\n[[parameter]]\nname = \"rolling_friction\"\nlo = 0\nhi = 1\n";
  const Ran bad = run_demcal("sweep " + cfg + " -o " + out + "_bad");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("no [sweep]"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

TEST(CalibrateCli, TwoParametersAgainstOneAngleReportTheValley) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_cli_valley");
  const std::string cfg = (dir / "both.toml").string(), out = (dir / "out").string();
  std::ofstream(cfg) << demcal::testing::kTinyStudyOneSeed << R"([calibration]
algorithm = "directl"
max_evaluations = 4
tolerance_deg = 2.0
target_aor = 22.0
[[parameter]]
name = "friction"
lo = 0.2
hi = 0.8
[[parameter]]
name = "rolling_friction"
lo = 0.0
hi = 0.6
)";
  const Ran r = run_demcal("calibrate " + cfg + " -o " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("one angle of repose cannot fix 2 parameters"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("valley (local linear fit AoR ="), std::string::npos) << r.output;
  std::ifstream result(fs::path(out) / "result.toml");
  std::stringstream rs;
  rs << result.rdbuf();
  EXPECT_NE(rs.str().find("valley_fit = ["), std::string::npos) << rs.str();
  EXPECT_NE(rs.str().find("valley_points = ["), std::string::npos);
  fs::remove_all(dir);
}

// Issue 15 items 4 and 7: the final point is the evaluated value nearest the fitted root, brought
// to final_seeds by running only the seeds it lacks (the same packings: common random numbers),
// not a new value run again on every seed. Every final evaluation is in evaluations.csv.
TEST(CalibrateCli, FinalPointAddsTheMissingSeedsToTheValueNearestTheRoot) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_cli_final_point");
  const std::string cfg = (dir / "final.toml").string(), out = (dir / "out").string();
  std::ofstream(cfg) << demcal::testing::kTinySecantStudy;
  const Ran r = run_demcal("calibrate " + cfg + " -o " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream csv(fs::path(out) / "evaluations.csv");
  std::string line;
  std::getline(csv, line);
  std::map<std::string, std::vector<std::string>> seeds_at;     // value -> seeds (search and final rows)
  std::vector<std::pair<std::string, std::string>> final_rows;  // (value, seed)
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    ASSERT_GE(f.size(), 5u) << line;
    if (f[0] == "fit_final") {
      final_rows.push_back({f[2], f[3]});
      EXPECT_GT(std::stod(f.back()), 0.0) << "the final evaluation's wall time: " << line;
    }
    seeds_at[f[2]].push_back(f[3]);
  }
  ASSERT_EQ(final_rows.size(), 1u) << r.output;  // one seed was missing: only it ran
  EXPECT_EQ(final_rows[0].second, "3");
  EXPECT_EQ(seeds_at[final_rows[0].first], (std::vector<std::string>{"1", "2", "3"})) << r.output;
  const toml::table t = toml::parse_file(out + "/result.toml");
  EXPECT_EQ(t["fit"]["final_seeds"].value_or(0), 3);
  // two seeds per search evaluation, one at the end
  EXPECT_EQ(t["fit"]["seed_runs"].value_or(0), 2 * t["fit"]["evaluations"].value_or(0) + 1) << r.output;
  fs::remove_all(dir);
}

// Issue 15 item 5: [size_bridge] runs the fitted value in a larger cylinder, fits the angle
// against d_mean / D and extrapolates to the lab's cylinder; --resume reads the bridge back.
TEST(CalibrateCli, SizeBridgeExtrapolatesTheFitToTheLabCylinder) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const fs::path dir = demcal::testing::fresh_dir("demcal_cli_size_bridge");
  const std::string cfg = (dir / "bridge.toml").string(), out = (dir / "out").string();
  const std::string study = std::string(demcal::testing::kTinyTestTable) + R"([evaluation]
seeds = [1, 2]
[calibration]
max_evaluations = 3
final_seeds = 2
target_aor = 26.0
)" DEMCAL_TINY_ROLLING_FRICTION_PARAMETER;
  std::ofstream(cfg) << study << "[size_bridge]\ndiameters = [0.015]\n";
  Ran bad = run_demcal("calibrate " + cfg + " -o " + out);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("[size_bridge], key 'diameters': each must exceed the fit's cylinder diameter 0.02 m"),
            std::string::npos)
      << bad.output;
  std::ofstream(cfg) << study << "[size_bridge]\ndiameters = [0.026]\nlab_diameter = 0.100\n";
  const Ran r = run_demcal("calibrate " + cfg + " -o " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  std::printf("%s\n", r.output.substr(r.output.find("size bridge:")).c_str());
  EXPECT_NE(r.output.find("size bridge: rolling_friction = "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rolling_friction for the lab's size: "), std::string::npos) << r.output;
  const toml::table t = toml::parse_file(out + "/result.toml");
  const auto* b = t["size_bridge"].as_table();
  ASSERT_NE(b, nullptr) << r.output;
  const double lab = (*b)["rolling_friction_lab"].value_or(kNaN);
  const toml::array* ci = (*b)["rolling_friction_lab_ci95"].as_array();
  ASSERT_NE(ci, nullptr);
  EXPECT_GE(lab, 0.0);
  EXPECT_LE(lab, 1.0);
  EXPECT_LE(ci->get(0)->value_or(kNaN), lab);
  EXPECT_GE(ci->get(1)->value_or(kNaN), lab);
  const toml::array* sizes = (*b)["diameters"].as_array();
  ASSERT_NE(sizes, nullptr);
  EXPECT_EQ(sizes->size(), 2u);  // the fit's own 20 mm (run at the fitted value) and 26 mm
  EXPECT_NEAR(sizes->get(0)->value_or(0.0), 0.020, 1e-12);
  EXPECT_NEAR(sizes->get(1)->value_or(0.0), 0.026, 1e-12);
  // the lab's angle at the fitted value is the line's value there: A + B d_mean / D_lab
  const double d_mean = 0.5 * (0.6e-3 + 1.0e-3) * 3.0;  // result.toml holds 6 digits
  EXPECT_NEAR((*b)["aor_at_lab"].value_or(kNaN),
              (*b)["intercept"].value_or(kNaN) + (*b)["slope_per_d_over_D"].value_or(kNaN) * d_mean / 0.100, 1e-3);
  EXPECT_TRUE(fs::exists(fs::path(out) / "size_bridge.png"));
  EXPECT_TRUE(fs::exists(fs::path(out) / "size_bridge.log.h5"));
  const Ran again = run_demcal("calibrate " + cfg + " -o " + out + " -q --resume");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("D = 26 mm (from log)"), std::string::npos) << again.output;
  fs::remove_all(dir);
}

// Issue 28 item 2: the paper's staged calibration. Stage 1 fits the sliding friction at mu_r = 0
// (its floor held at rolling friction 0.3, for that stage only), stage 2 the rolling friction at
// that value; stage 2's interval carries stage 1's (the test run at both ends of it with the final
// point's seeds), both angles are fitted jointly with their 2-D region, and a resumed run reads the
// carried runs back.
TEST(CalibrateCli, TheStagedCalibrationCarriesTheFirstStagesIntervalIntoTheSecond) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_cli_staged");
  const std::string cfg = (dir / "staged.toml").string(), out = (dir / "out").string();
  std::ofstream(cfg) << "\n[test]\n" DEMCAL_TINY_TEST_FIELDS R"([evaluation]
seeds = [1, 2]
[calibration]
max_evaluations = 3
final_seeds = 2
tolerance_deg = 0.5
xtol = 0.02
[[parameter]]
name = "friction"
lo = 0.1
hi = 0.9
initial = 0.3
[[parameter]]
name = "rolling_friction"
lo = 0.02
hi = 1.0
initial = 0.2
[[stage]]
name = "glass"
target_aor = 18.0
fit = ["friction"]
set = { rolling_friction = 0.0, wall_rolling_friction = 0.3 }
[[stage]]
name = "sand"
target_aor = 26.0
fit = ["rolling_friction"]
)";
  const Ran r = run_demcal("calibrate " + cfg + " -o " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const toml::table t = toml::parse_file(out + "/result.toml");
  // the first stage's floor was its own; the second stage's walls are the grains' own again
  EXPECT_NE(t["glass"]["wall_protocol"].value_or(std::string()).find("rolling friction 0.3"), std::string::npos);
  EXPECT_EQ(t["sand"]["wall_protocol"].value_or(std::string()).find("rolling friction 0.3"), std::string::npos)
      << "a stage's set must hold for that stage only";
  const auto interval = [&](const char* stage, const char* key) {
    const toml::array* a = t[stage][key].as_array();
    EXPECT_TRUE(a && a->size() == 2) << stage << "." << key << "\n" << r.output;
    return a && a->size() == 2 ? std::pair{(*a)[0].value_or(NAN), (*a)[1].value_or(NAN)} : std::pair{NAN, NAN};
  };
  const auto glass = interval("glass", "friction_ci95");
  const auto carried = interval("sand", "carried_friction_interval");
  EXPECT_NEAR(carried.first, glass.first, 1e-5);  // result.toml's 6 digits
  EXPECT_NEAR(carried.second, glass.second, 1e-5);
  const auto own = interval("sand", "rolling_friction_own_ci95"), total = interval("sand", "rolling_friction_ci95");
  EXPECT_LE(total.first, own.first);  // the carried part widens the interval on both sides (or keeps it)
  EXPECT_GE(total.second, own.second);
  const auto shift = interval("sand", "carried_friction_shift");
  EXPECT_TRUE(std::isfinite(shift.first) && std::isfinite(shift.second));
  // the carried runs: at both ends, at the final point, with its seeds
  const double x_ref = t["sand"]["final_point"].value_or(NAN);
  {
    const demcal::io::Hdf5EvaluationLog log(out + "/sand_carry.log.h5", {"carried_value", "rolling_friction"},
                                            demcal::io::read_config_file(cfg), true);
    ASSERT_GE(log.evaluations().size(), 1u);
    for (const auto& e : log.evaluations()) {
      ASSERT_EQ(e.x.size(), 2u);
      EXPECT_NEAR(e.x[1], x_ref, 1e-5 * x_ref);
      EXPECT_TRUE(std::fabs(e.x[0] - glass.first) < 1e-5 || std::fabs(e.x[0] - glass.second) < 1e-5) << e.x[0];
      EXPECT_EQ(e.seeds.size(), static_cast<std::size_t>(t["sand"]["final_seeds"].value_or(0)));
    }
  }
  // the joint fit: its answer, its intervals and its picture
  EXPECT_TRUE(t["joint"]["friction"].is_number()) << r.output;
  EXPECT_TRUE(t["joint"]["rolling_friction_ci95"].is_array()) << r.output;
  EXPECT_TRUE(fs::exists(fs::path(out) / "joint_region.png"));
  EXPECT_NE(r.output.find("joint fit of both angles"), std::string::npos) << r.output;

  const Ran again = run_demcal("calibrate " + cfg + " -o " + out + " -q --resume");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("(from log): AoR"), std::string::npos) << again.output;
  const toml::table u = toml::parse_file(out + "/result.toml");
  EXPECT_EQ(u["sand"]["rolling_friction_ci95"].as_array()->at(0).value_or(NAN), total.first);
  fs::remove_all(dir);
}

// Issue 28 item 1: the bridge adds seeds, a batch at a time, where they narrow the simulations'
// part of the bridged value's interval most per particle-step, among its sizes and
// more_diameters, until the target or its budget (a count of particle-steps: the choices are
// reproducible); then the lab's cylinder runs at the bridged value, every estimator's angle per seed.
TEST(CalibrateCli, TheSizeBridgeAddsSeedsUntilItsBudgetAndVerifiesAtTheLabsSize) {
  const fs::path dir = demcal::testing::fresh_dir("demcal_cli_bridge_seeds");
  const std::string cfg = (dir / "bridge.toml").string(), out = (dir / "out").string();
  std::ofstream(cfg) << demcal::testing::kTinyTestTable << R"([evaluation]
seeds = [1, 2]
[calibration]
max_evaluations = 3
final_seeds = 2
target_aor = 26.0
)" DEMCAL_TINY_ROLLING_FRICTION_PARAMETER R"([size_bridge]
diameters = [0.023]
lab_diameter = 0.026
more_diameters = [0.026]
target_half_width = 0.001
max_particle_steps = 6e8
verify_at_lab_size = true
verify_seeds = 2
)";
  const Ran r = run_demcal("calibrate " + cfg + " -o " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const toml::table t = toml::parse_file(out + "/result.toml");
  const auto* b = t["size_bridge"].as_table();
  ASSERT_NE(b, nullptr) << r.output;
  EXPECT_EQ((*b)["target_reached"].value_or(true), false);
  EXPECT_NE((*b)["stop"].value_or(std::string()).find("budget"), std::string::npos) << r.output;
  EXPECT_LE((*b)["particle_steps"].value_or(1e99), 6e8);
  double seeds = 0;
  for (const auto& n : *(*b)["seeds_per_size"].as_array()) seeds += n.value_or(0.0);
  EXPECT_GT(seeds, 4) << "more seeds than the two sizes' first two each\n" << r.output;
  const double sim = (*b)["rolling_friction_lab_simulation_half_width"].value_or(NAN);
  const toml::array* all = (*b)["rolling_friction_lab_ci95"].as_array();
  ASSERT_NE(all, nullptr);
  EXPECT_GT(0.5 * (all->get(1)->value_or(0.0) - all->get(0)->value_or(0.0)), 0.0);
  EXPECT_GT((*b)["rolling_friction_lab_pile_half_width"].value_or(0.0), 0.0);
  EXPECT_GT(sim, 0.0);
  // the lab's size at the bridged value, 2 seeds, each estimator's angle per seed
  const auto* lab = t["lab_size"].as_table();
  ASSERT_NE(lab, nullptr) << r.output;
  EXPECT_NEAR((*lab)["rolling_friction"].value_or(NAN), (*b)["rolling_friction_lab"].value_or(NAN), 1e-5);
  EXPECT_EQ((*lab)["seeds"].value_or(0), 2);
  for (const char* est : {"silhouette", "profile", "cone"})
    EXPECT_EQ((*lab)[std::string("aor_") + est + "_per_seed"].as_array()->size(), 2u) << est;
  EXPECT_TRUE((*lab)["aor_ci95"].is_array());
  // resumed: every run read back, the same choices and answer
  const Ran again = run_demcal("calibrate " + cfg + " -o " + out + " -q --resume");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(again.output.find("D = 23 mm:"), std::string::npos) << "a bridge run ran again\n" << again.output;
  const toml::table u = toml::parse_file(out + "/result.toml");
  EXPECT_EQ(u["size_bridge"]["rolling_friction_lab"].value_or(NAN), (*b)["rolling_friction_lab"].value_or(NAN));
  EXPECT_EQ(u["lab_size"]["aor"].value_or(NAN), (*lab)["aor"].value_or(NAN));
  fs::remove_all(dir);
}
