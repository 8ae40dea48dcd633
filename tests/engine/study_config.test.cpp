// SPDX-License-Identifier: GPL-3.0-or-later
// Study configs (demcal calibrate / sweep): defaults, stages, sweeps, and precise errors for an
// unknown key, an out-of-range value, a bad name and a missing file.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "engine/study_config.hpp"

using namespace demcal;

namespace {

std::string error_of(const std::string& text) {
  try {
    engine::load_study_text(text, "study.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kStaged = R"(
[test]
diameter = 0.03
fill_height = 0.03
[evaluation]
seeds = [1, 2, 3]
estimator = "cone"
[calibration]
algorithm = "bobyqa"
tolerance_deg = 0.3
max_evaluations = 9
[[parameter]]
name = "friction"
lo = 0.1
hi = 0.9
[[parameter]]
name = "rolling_friction"
lo = 0.0
hi = 1.0
initial = 0.2
[[stage]]
name = "glass_beads"
target_aor = 23.5
fit = ["friction"]
set = { rolling_friction = 0.0 }
[[stage]]
name = "sand"
target_aor = 29.0
fit = ["rolling_friction"]
)";

}  // namespace

TEST(StudyConfig, StagedCalibrationParses) {
  const engine::StudyConfig c = engine::load_study_text(kStaged, "study.toml");
  EXPECT_DOUBLE_EQ(c.test.diameter, 0.03);
  EXPECT_EQ(c.seeds, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(c.estimator, "cone");
  EXPECT_EQ(c.optimiser.algorithm, "bobyqa");
  EXPECT_EQ(c.optimiser.max_evaluations, 9);
  ASSERT_EQ(c.parameters.size(), 2u);
  EXPECT_DOUBLE_EQ(c.parameters[0].initial, 0.5);  // the middle of the range by default
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_EQ(c.stages[0].fit, std::vector<std::string>{"friction"});
  EXPECT_DOUBLE_EQ(c.stages[0].set.at("rolling_friction"), 0.0);
  EXPECT_DOUBLE_EQ(c.stages[1].target_aor, 29.0);
}

TEST(StudyConfig, OneStageFromParametersAndASweepGrid) {
  const engine::StudyConfig c = engine::load_study_text(R"(
[calibration]
target_aor = 31
[[parameter]]
name = "rolling_friction"
lo = 0
hi = 1
[sweep]
set = { friction = 0.4 }
[[sweep.axis]]
parameter = "rolling_friction"
values = [0, 0.5, 1]
)",
                                                        "study.toml");
  ASSERT_EQ(c.stages.size(), 1u);
  EXPECT_DOUBLE_EQ(c.stages[0].target_aor, 31.0);
  ASSERT_EQ(c.sweep_axes.size(), 1u);
  EXPECT_EQ(c.sweep_axes[0].values.size(), 3u);
  EXPECT_DOUBLE_EQ(c.sweep_set.at("friction"), 0.4);
}

TEST(StudyConfig, ErrorsNameFileTableKeyValueAndExpectation) {
  EXPECT_NE(error_of("[test]\ndiamter = 0.03\n")
                .find("study.toml [test], key 'diamter': 'diamter' is not a "
                      "lifting-cylinder input (known: diameter"),
            std::string::npos)
      << error_of("[test]\ndiamter = 0.03\n");
  EXPECT_NE(error_of("[evaluation]\nestimator = \"photo\"\n").find("'photo' is not an estimator"), std::string::npos);
  EXPECT_NE(error_of("[evaluation]\nseeds = [1, 1]\n").find("seeds must differ"), std::string::npos);
  EXPECT_NE(error_of("[evaluation]\nthreads_per_run = 0\n").find("value 0 is out of range [1, 1024]"),
            std::string::npos);
  EXPECT_NE(error_of("[calibration]\ntolerance_deg = -1\n").find("key 'tolerance_deg': value -1 is out of range"),
            std::string::npos);
  EXPECT_NE(error_of("[calibration]\nobjective = \"piv_field\"\n").find("not measured by the lifting-cylinder test"),
            std::string::npos);
  EXPECT_NE(error_of("[calibration]\nobjective = \"volume\"\n").find("unknown objective 'volume'"), std::string::npos);
  EXPECT_NE(error_of("[calibration]\nspeed = 3\n").find("unknown key 'speed' (allowed here:"), std::string::npos);
  EXPECT_NE(error_of("[[parameter]]\nname = \"mu\"\nlo = 0\nhi = 1\n").find("'mu' is not a lifting-cylinder input"),
            std::string::npos);
  EXPECT_NE(error_of("[[parameter]]\nname = \"friction\"\nlo = 1\nhi = 0\n").find("must be greater than lo"),
            std::string::npos);
  EXPECT_NE(error_of("[[parameter]]\nname = \"friction\"\nlo = 0\nhi = 1\n[[stage]]\ntarget_aor = 29\nfit = "
                     "[\"rolling_friction\"]\n")
                .find("'rolling_friction' is not one of the [[parameter]] tables"),
            std::string::npos);
  EXPECT_NE(error_of("[sweep]\nset = { friction = 0.4 }\n").find("a sweep needs at least one [[sweep.axis]]"),
            std::string::npos);
  EXPECT_NE(error_of("[test]\ndiameter = \"big\"\n").find("key 'diameter': expected a number"), std::string::npos);
  // issue 30 item 20: two axes on one parameter, an axis over a value [sweep] set fixes, and a size
  // bridge on one seed twice were read silently
  const std::string axis = "[[sweep.axis]]\nparameter = \"friction\"\nvalues = [0.3, 0.5]\n";
  EXPECT_NE(error_of("[sweep]\n" + axis + axis).find("'friction' has an axis already"), std::string::npos);
  EXPECT_NE(error_of("[sweep]\nset = { friction = 0.4 }\n" + axis).find("also fixed by [sweep] set"),
            std::string::npos);
  EXPECT_NE(error_of("[[parameter]]\nname = \"rolling_friction\"\nlo = 0\nhi = 1\n[size_bridge]\ndiameters = "
                     "[0.045]\nseeds = [1, 1]\n")
                .find("[size_bridge], key 'seeds': seeds must differ"),
            std::string::npos);
  EXPECT_NE(error_of("[test\n").find("study.toml:1:"), std::string::npos);
  try {
    engine::load_study_file("/nonexistent/study.toml");
    FAIL() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("config file '/nonexistent/study.toml': cannot open it"), std::string::npos);
  }
}

TEST(StudyConfig, ValuesOutsideTheirPhysicalRangeAreRefusedWhenRead) {
  // Issue 14, item 4: a negative rolling friction passed the reader and surfaced later as a failed,
  // penalised evaluation. Every input is declared once with its unit and range
  // (lifting_cylinder_fields()); the [test] table, [[parameter]] bounds, sweep values and `set`
  // tables are all read by io/field_reader.
  EXPECT_EQ(error_of("[test]\nrolling_friction = -0.2\n"),
            "study.toml [test], key 'rolling_friction': value -0.2 is outside the physical range [0, 10] of "
            "rolling_friction (grain-grain rolling friction)");
  EXPECT_NE(error_of("[test]\npoisson_ratio = 0.5\n").find("outside the physical range [0, 0.5) of poisson_ratio"),
            std::string::npos);
  EXPECT_NE(error_of("[test]\ndiameter = 0\n").find("outside the physical range (0, 10] m of diameter"),
            std::string::npos);
  EXPECT_NE(error_of("[[parameter]]\nname = \"friction\"\nlo = -1\nhi = 1\n")
                .find("study.toml [[parameter]] #1, key 'lo': value -1 is outside the physical range"),
            std::string::npos);
  EXPECT_NE(error_of("[sweep]\n[[sweep.axis]]\nparameter = \"friction\"\nvalues = [0.3, -0.2]\n")
                .find("key 'values': value -0.2 is outside the physical range [0, 10] of friction"),
            std::string::npos);
  EXPECT_NE(error_of("[sweep]\nset = { restitution = 0 }\n[[sweep.axis]]\nparameter = \"friction\"\nvalues = [0.3]\n")
                .find("key 'restitution': value 0 is outside the physical range (0.05, 1] of restitution"),
            std::string::npos);
  EXPECT_NE(error_of("[sensitivity]\n[[sensitivity.parameter]]\nname = \"density\"\nlo = -5\nhi = 3000\n")
                .find("key 'lo': value -5 is outside the physical range [1, 100000] kg/m^3 of density"),
            std::string::npos);
  // values inside the range still read, and a value computed at run time is checked by the table
  EXPECT_EQ(error_of("[test]\nrolling_friction = 0\nfriction = 10\n"), "(no error)");
  experiments::LiftingCylinderSpec s;
  EXPECT_THROW(engine::set_test_field(s, "wall_friction", -0.1), InputError);
  engine::set_test_field(s, "wall_friction", 0.25);
  EXPECT_EQ(s.wall_friction, 0.25);
}
