// SPDX-License-Identifier: GPL-3.0-or-later
// The calibration engine end to end, at CI size (experiments/joint/tiny_joint.toml, smaller):
// `demcal calibrate` of a study with two [[objective]] tables fits one rolling friction to a
// lifting-cylinder angle and to demcal's PIV of a rendered sinkhole box at once, logs every
// measurement of both experiments per seed, and --resume answers every evaluation from the log.
// Also: the study reader's errors (engine/joint_study.hpp).
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "engine/joint_study.hpp"
#include "io/evaluation_log.hpp"
#include "support/run_demcal.hpp"
#include "support/tiny_cylinder.hpp"

namespace fs = std::filesystem;
using demcal::testing::run_demcal;

namespace {

const char* kBox = R"(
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
)";

const char* kCylinder = "\n[experiment.lifting_cylinder]\n" DEMCAL_TINY_TEST_FIELDS;  // support/tiny_cylinder.hpp

std::string error_of(const std::string& text) {
  try {
    demcal::engine::load_joint_study(text, "joint.toml");
  } catch (const demcal::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(JointCalibration, OneRollingFrictionFitsAnAngleAndAPivFieldAtOnce) {
  const fs::path d = demcal::testing::fresh_dir("demcal_joint");
  const std::string D = d.string();
  std::ofstream(d / "truth.toml") << "[sinkhole]" << kBox << "threads = 1\nseed = 77\n"
                                  << "[render]\ntimes = [0.0, 0.01, 0.02]\npx_per_m = 5000.0\n"
                                     "window = [-0.030, 0.030, 0.0, 0.033]\n[output]\ndirectory = \""
                                  << D << "/truth\"\n";
  std::ofstream(d / "piv.toml") << R"([images]
files = ["truth/frames/frame_000.png", "truth/frames/frame_001.png", "truth/frames/frame_002.png"]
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
[output]
directory = ")" << D << "/piv\"\n";
  std::ofstream(d / "joint.toml") << kCylinder << "[experiment.sinkhole]" << kBox << R"(
[evaluation]
seeds = [1]
[[objective]]
kind = "measurement"
experiment = "lifting_cylinder"
measurement = "aor_silhouette_deg"
target = 21.38
scale = 1.06
[[objective]]
kind = "piv_field"
experiment = "sinkhole"
measured = ["piv/frame_0001.csv", "piv/frame_0002.csv"]
times = [0.01, 0.02]
window = 0.0082
weight = 100.0
[calibration]
max_evaluations = 3
initial_step = 0.15
[[parameter]]
name = "rolling_friction"
lo = 0.05
hi = 0.8
initial = 0.1
[output]
directory = ")" << D << "/fit\"\n";
  ASSERT_EQ(run_demcal("run " + D + "/truth.toml -q").status, 0);
  ASSERT_EQ(run_demcal("piv " + D + "/piv.toml").status, 0);
  const auto fit = run_demcal("calibrate " + D + "/joint.toml");
  ASSERT_EQ(fit.status, 0) << fit.output;
  EXPECT_NE(fit.output.find("2 objective(s) over 2 experiment(s)"), std::string::npos) << fit.output;
  EXPECT_NE(fit.output.find("best: rolling_friction="), std::string::npos) << fit.output;
  const toml::table r = toml::parse_file(D + "/fit/result.toml");
  const double mu_r = r["rolling_friction"].value_or(-1.0);
  EXPECT_GE(mu_r, 0.05);  // at mu_r = 0 on walls of the grains' own material, the pile never comes to rest
  EXPECT_LE(mu_r, 0.8);
  EXPECT_EQ(r["evaluations"].value_or(0LL), 3);
  // one parameter: the grid fit (engine/grid_fit) with its interval, or "not identified"
  const toml::array* ci = r["rolling_friction_ci95"].as_array();
  ASSERT_NE(ci, nullptr);
  EXPECT_LE(ci->get(0)->value_or(1.0), mu_r + 1e-12);
  EXPECT_GE(ci->get(1)->value_or(-1.0), mu_r - 1e-12);
  EXPECT_TRUE(r["identified"].is_boolean());
  EXPECT_EQ(r["term1"]["experiment"].value_or(std::string()), "lifting_cylinder");
  EXPECT_EQ(r["term2"]["kind"].value_or(std::string()), "piv_field");

  // every measurement of both experiments, per seed, and each term's misfit are in the log; the
  // objective is the weighted sum of the terms
  std::ifstream in(D + "/joint.toml");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  demcal::io::Hdf5EvaluationLog log(D + "/fit/fit.log.h5", {"rolling_friction"}, text, true);
  ASSERT_EQ(log.evaluations().size(), 3u);
  double first = log.evaluations().front().objective, best = INFINITY;
  for (const auto& e : log.evaluations()) {
    ASSERT_FALSE(e.failed) << e.message;
    best = std::min(best, e.objective);
    for (const char* m :
         {"lifting_cylinder.aor_profile_deg", "lifting_cylinder.aor_cone_deg", "lifting_cylinder.aor_silhouette_deg",
          "sinkhole.void_ratio", "term1.misfit", "term2.misfit", "term2.piv_misfit"})
      ASSERT_EQ(e.measurements.count(m), 1u) << m;
    EXPECT_NEAR(e.objective, e.measurements.at("term1.misfit")[0] + 100.0 * e.measurements.at("term2.misfit")[0],
                1e-9 * e.objective);
    EXPECT_GT(e.measurements.at("sinkhole.void_ratio")[0], 0.3);
    // where the information is: the PIV term's error per frame and zone (default zones of the gate)
    for (const char* m : {"term2.part.frame1.gate", "term2.part.frame1.flanks", "term2.part.frame1.outside"}) {
      ASSERT_EQ(e.measurements.count(m), 1u) << m;
      ASSERT_EQ(e.measurements.count(std::string(m) + ".per_seed"), 1u) << m;
      EXPECT_EQ(e.measurements.at(std::string(m) + ".per_seed").size(), e.seeds.size()) << m;
    }
  }
  const std::string info = demcal::testing::slurp(fs::path(D) / "fit" / "information.csv");
  EXPECT_NE(info.find("term2,frame1.gate,"), std::string::npos) << info;
  EXPECT_TRUE(fs::exists(fs::path(D) / "fit" / "information.md"));
  EXPECT_TRUE(fs::exists(fs::path(D) / "fit" / "information.png"));
  EXPECT_LE(best, first);
  EXPECT_NEAR(r["objective"].value_or(-1.0), best, 1e-8 * best);
  log.close();

  const auto again = run_demcal("calibrate " + D + "/joint.toml --resume");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("[3/3] (from log)"), std::string::npos) << again.output;
  fs::remove_all(d);
}

TEST(JointCalibration, StudyErrorsNameTheTableAndKey) {
  const std::string piv = "[[objective]]\nkind = \"measurement\"\nexperiment = \"lifting_cylinder\"\n";
  EXPECT_NE(error_of("[experiment.drum]\n").find("unknown experiment 'drum'"), std::string::npos);
  EXPECT_NE(error_of(std::string(kCylinder) + "rolling_friction = -1\n")
                .find("[experiment.lifting_cylinder], key 'rolling_friction': value -1 is outside the physical range"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kCylinder) + piv + "measurement = \"void_ratio\"\ntarget = 0.6\n")
                .find("'void_ratio' is not measured by the lifting_cylinder test"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kCylinder) + piv +
                     "measurement = \"aor_cone_deg\"\ntarget = 30\n"
                     "[[objective]]\nkind = \"measurement\"\n"
                     "experiment = \"sinkhole\"\nmeasurement = \"void_ratio\"\n"
                     "target = 0.6\n")
                .find("'sinkhole' has no [experiment.sinkhole] table"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kCylinder) + piv +
                     "measurement = \"aor_cone_deg\"\ntarget = 30\n"
                     "[[parameter]]\nname = \"box_friction\"\nlo = 0\nhi = 1\n")
                .find("'box_friction' is not an input of the study's experiments"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kCylinder) + "contact_model = \"hooke_history\"\n").find("spring stiffness"),
            std::string::npos);
  EXPECT_EQ(error_of(std::string(kCylinder) + piv +
                     "measurement = \"aor_cone_deg\"\ntarget = 30\n"
                     "[[parameter]]\nname = \"rolling_friction\"\nlo = 0\nhi = 1\n"),
            "(no error)");
  // issue 30 item 11: a measured field that has not been made yet says what makes it
  EXPECT_NE(error_of("[experiment.sinkhole]\n[[objective]]\nkind = \"piv_field\"\nexperiment = \"sinkhole\"\n"
                     "measured = [\"not_made_yet/frame_0001.csv\"]\ntimes = [0.01]\n")
                .find("does not exist (a measured field is a PIV output, demcal piv"),
            std::string::npos);
  // a twin's known value: inside the parameter's range, for one parameter only
  EXPECT_NE(error_of(std::string(kCylinder) + piv +
                     "measurement = \"aor_cone_deg\"\ntarget = 30\n"
                     "[[parameter]]\nname = \"rolling_friction\"\nlo = 0\nhi = 1\n"
                     "[output]\nknown_value = 1.5\n")
                .find("[output], key 'known_value': value 1.5 is out of range [0, 1]"),
            std::string::npos);
  EXPECT_EQ(error_of(std::string(kCylinder) + piv +
                     "measurement = \"aor_cone_deg\"\ntarget = 30\n"
                     "[[parameter]]\nname = \"rolling_friction\"\nlo = 0\nhi = 1\n"
                     "[output]\nknown_value = 0.3\n"),
            "(no error)");
}
