// SPDX-License-Identifier: GPL-3.0-or-later
// The one reader of a search's settings (io/optimiser_reader.hpp): every table that holds them
// refuses an unknown algorithm where it is read, naming the known ones, and the same range for
// each number ([calibration] of both study forms, [packing] and [calibrate] of a sinkhole case).
#include "io/optimiser_reader.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "engine/joint_study.hpp"
#include "engine/sinkhole_case.hpp"
#include "engine/study_config.hpp"
#include "support/tiny_cylinder.hpp"

using namespace demcal;

namespace {
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(OptimiserReader, DefaultsRangesAndAlgorithmsAreThoseOfOneReader) {
  const toml::table t = io::parse_toml("algorithm = \"neldermead\"\nxtol = 0.5\n", "s.toml");
  io::Reader r(t, "s.toml [calibration]");
  calib::OptimiserSettings d;
  d.max_evaluations = 7;
  const calib::OptimiserSettings o = io::read_optimiser(r, d);
  EXPECT_EQ(o.algorithm, "neldermead");
  EXPECT_EQ(o.max_evaluations, 7);
  EXPECT_EQ(o.xtol_abs, 0.5);
  for (const char* ok : {"bobyqa", "directl+bobyqa", "secant", "cobyla"}) EXPECT_NO_THROW(calib::check_algorithm(ok));
  EXPECT_THROW(calib::check_algorithm("directl+nope"), InputError);
  const toml::table g = io::parse_toml("algorithm = \"grid\"\n", "s.toml");
  io::Reader rg(g, "s.toml [calibration]");
  io::OptimiserKeys keys;
  keys.also = {"grid"};
  EXPECT_EQ(io::read_optimiser(rg, d, keys).algorithm, "grid");
}

TEST(OptimiserReader, EveryTableRefusesAnUnknownAlgorithmWhereItIsRead) {
  const std::string known = "known: bobyqa, cobyla, directl, neldermead, sbplx";
  const std::string study =
      std::string(demcal::testing::kTinyTestTable) +
      "[calibration]\ntarget_aor = 29.0\nalgorithm = \"nope\"\n" DEMCAL_TINY_ROLLING_FRICTION_PARAMETER;
  EXPECT_NE(error_of([&] { engine::load_study_text(study, "s.toml"); }).find(known), std::string::npos)
      << error_of([&] { engine::load_study_text(study, "s.toml"); });
  const std::string joint =
      "[experiment.lifting_cylinder]\n[[objective]]\nkind = \"measurement\"\nexperiment = \"lifting_cylinder\"\n"
      "measurement = \"aor_silhouette_deg\"\ntarget = 29.0\n[calibration]\nalgorithm = \"nope\"\n"
      "[[parameter]]\nname = \"rolling_friction\"\nlo = 0.0\nhi = 1.0\n";
  const std::string je = error_of([&] { engine::load_joint_study(joint, "j.toml"); });
  EXPECT_NE(je.find(known), std::string::npos) << je;
  EXPECT_NE(je.find("or grid"), std::string::npos) << je;
  const std::string box = "[sinkhole]\nwidth = 0.08\nsoil_height = 0.03\ngate_width = 0.025\nlayer_height = 0.03\n";
  const std::string pe = error_of([&] {
    engine::load_sinkhole_case(box +
                                   "[packing]\ntarget_void_ratio = 0.8\nalgorithm = \"nope\"\n"
                                   "[[packing.parameter]]\nname = \"prep_friction\"\nlo = 0\nhi = 0.8\ninitial = 0.3\n",
                               "c.toml");
  });
  EXPECT_NE(pe.find("[packing], key 'algorithm'"), std::string::npos) << pe;
  EXPECT_NE(pe.find(known), std::string::npos) << pe;
  const std::string ke =
      error_of([&] { engine::load_sinkhole_case(box + "[packing]\nmax_evaluations = 0\n", "c.toml"); });
  EXPECT_NE(ke.find("'max_evaluations'"), std::string::npos) << ke;
}
