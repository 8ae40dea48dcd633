// SPDX-License-Identifier: GPL-3.0-or-later
// The sinkhole (trapdoor) test on a small box end to end (CI size: 80 mm wide, 30 mm soil, gate
// 25 mm, about 1,300 grains): the packing fit hits its target void ratio, the gate opens, grains
// drain and are counted, T_c is found, the stages come in order and the outputs are written. Also
// the stage rules on hand-made data and the case-file errors.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <toml++/toml.h>

#include "core/error.hpp"
#include "experiments/sinkhole_trapdoor/sinkhole.hpp"
#include "engine/case_run.hpp"
#include "engine/sinkhole_case.hpp"

using namespace demcal;
using namespace demcal::experiments;
using namespace demcal::engine;
using demcal::engine::CaseRunOptions;
using demcal::engine::run_sinkhole_case;
namespace fs = std::filesystem;

namespace {

const char* kSmallCase = R"(
[sinkhole]
width = 0.080
soil_height = 0.030
gate_width = 0.025
periodic_y = true
layer_height = 0.030
max_drain_time = 0.25
after_open = 0.02
threads = 1
seed = 5

[packing]
target_void_ratio = 0.80
tolerance = 0.01
initial_step = 0.1
max_evaluations = 8

[[packing.parameter]]
name = "prep_friction"
lo = 0.0
hi = 0.8
initial = 0.1
also = ["prep_rolling_friction"]

[output]
checkpoint_interval = 0.0   # a drainage checkpoint at every observation (for the interruption below)
)";

std::vector<std::vector<double>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST(SinkholeTrapdoor, SmallBoxEndToEnd) {
  const fs::path out = fs::temp_directory_path() / ("demcal_sinkhole_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const SinkholeCase c = load_sinkhole_case(kSmallCase, "small.toml");
  ASSERT_EQ(run_sinkhole_case(c, {out.string(), false, true, 0}), 0);
  const toml::table s = toml::parse_file((out / "summary.toml").string());
  // the fit (on the box itself) reached the target, and the drained box is the one it measured
  EXPECT_TRUE(s["fit_reached"].value_or(false));
  EXPECT_NEAR(s["fit_void_ratio"].value_or(0.0), 0.80, 0.01);
  EXPECT_DOUBLE_EQ(s["void_ratio_core"].value_or(0.0), s["fit_void_ratio"].value_or(1.0));
  EXPECT_TRUE(s["packing_reused"].value_or(false));
  const long long n = s["particles"].value_or(0LL);
  EXPECT_GT(n, 800);
  // drained and counted; T_c found; stages in order
  const long long lost = s["lost_particles"].value_or(0LL);
  EXPECT_GT(lost, 50);
  const double tc = s["critical_time_s"].value_or(-1.0);
  EXPECT_GT(tc, 0.0);
  EXPECT_LT(tc, 0.25);
  EXPECT_GT(s["stage2_s"].value_or(-1.0), 0.0);
  EXPECT_LE(s["stage2_s"].value_or(-1.0), tc);
  // the series: grains in the box + grains lost = the packing's count at every observation; the
  // lost count never decreases; the surface settles by the threshold at T_c
  const auto rows = read_csv(out / "series.csv");
  ASSERT_GT(rows.size(), 20u);
  double prev_lost = 0;
  for (const auto& r : rows) {
    EXPECT_EQ(static_cast<long long>(r[1] + r[2]), n);
    EXPECT_GE(r[2], prev_lost);
    prev_lost = r[2];
  }
  EXPECT_EQ(static_cast<long long>(rows.back()[2]), lost);
  for (const auto& r : rows) {  // settlement (mm) below the threshold before T_c (summary.toml holds
                                // 6 digits, series.csv 8; observations are 1 ms apart)
    if (r[0] < tc - 1e-6) {
      EXPECT_LT(r[4], 1.2);
    }
  }
  for (const char* f : {"w_front_Tc.png", "strain_volumetric_T1.00.png", "z_over_Dt.png", "strong_contacts.png",
                        "network_stage1-2.png", "fields.h5", "networks.h5", "snapshots.xdmf", "packing.h5"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // the comparison report reads the outputs back
  const std::string cmd = std::string(DEMCAL_EXE) + " sinkhole-report " + out.string() + " -o " +
                          (out / "report").string() + " > /dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(out / "report" / "cases.md"));
  EXPECT_TRUE(fs::exists(out / "report" / "z_over_Dt_small.png"));
  // a second start refuses to overwrite the fit log; --resume replays the fit from its log, re-uses
  // the packing and drains it again to the same T_c (same binary, same threads: bit for bit)
  EXPECT_THROW(run_sinkhole_case(c, {out.string(), false, true, 0}), InputError);
  ASSERT_EQ(run_sinkhole_case(c, {out.string(), true, true, 0}), 0);
  const toml::table s2 = toml::parse_file((out / "summary.toml").string());
  EXPECT_TRUE(s2["packing_reused"].value_or(false));
  EXPECT_EQ(s2["critical_time_s"].value_or(0.0), tc);
  EXPECT_EQ(s2["lost_particles"].value_or(0LL), lost);
  // a drainage interrupted after 40 checkpoints (40 ms) and resumed writes the same series, bit for bit
  auto text = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string series_whole = text(out / "series.csv");
  CaseRunOptions interrupted{out.string(), true, true, 0};
  interrupted.interrupt_after_checkpoints = 40;
  EXPECT_THROW(run_sinkhole_case(c, interrupted), SimulationError);
  EXPECT_TRUE(fs::exists(out / "drain_checkpoint.h5"));
  EXPECT_LT(read_csv(out / "series.csv").size(), rows.size());
  ASSERT_EQ(run_sinkhole_case(c, {out.string(), true, true, 0}), 0);
  EXPECT_EQ(text(out / "series.csv"), series_whole);
  const toml::table s3 = toml::parse_file((out / "summary.toml").string());
  EXPECT_EQ(s3["critical_time_s"].value_or(0.0), tc);
  EXPECT_EQ(s3["lost_particles"].value_or(0LL), lost);
  EXPECT_FALSE(fs::exists(out / "drain_checkpoint.h5"));  // removed once the drainage is complete
  fs::remove_all(out);
}

TEST(SinkholeTrapdoor, TappingDensifiesALooseFrictionalPacking) {
  // Issue 13 item 14: compaction = "tap". A column settled with friction (a loose packing) and then
  // tapped at Gamma = 2.5 ends denser than the same column untapped (the tapping experiments of
  // Knight et al. 1995: tapped frictional beads compact towards random close packing).
  SinkholeSpec s;
  s.soil_height = 0.030;
  s.layer_height = 0.030;
  s.periodic_y = true;
  s.prep_friction = 0.5, s.prep_rolling_friction = 0.5;
  s.threads = 1;
  s.seed = 7;
  PackingReport plain, tapped;
  prepare_packing(s, &plain, 0.03);
  s.compaction = "tap";
  s.tap_intensity = 2.5;
  s.tap_count = 8;
  prepare_packing(s, &tapped, 0.03);
  std::printf("column 30 x 30 mm: e = %.4f untapped, %.4f after 8 taps at Gamma 2.5 (%zu, %zu grains)\n",
              plain.core.void_ratio, tapped.core.void_ratio, plain.particles, tapped.particles);
  EXPECT_LT(tapped.core.void_ratio, plain.core.void_ratio - 0.02);
}

TEST(SinkholeTrapdoor, TappingFromTheLastLayerTapsOnlyTheWholeBox) {
  // Issue 27 item 5: tap_from_layer = the number of layers taps the whole box once, at the end.
  // Two 15 mm layers, 4 taps of 1 / 30 s + 30 ms: tapping both layers simulates 4 x 63.3 ms more
  // than tapping the last only (the settling stages end on their own rest criterion, so the
  // difference is that within their spread); and the key of the packing tells the two apart.
  SinkholeSpec s;
  s.soil_height = 0.030;
  s.layer_height = 0.015;
  s.periodic_y = true;
  s.prep_friction = 0.5, s.prep_rolling_friction = 0.5;
  s.threads = 1;
  s.seed = 7;
  s.compaction = "tap";
  s.tap_intensity = 2.5;
  s.tap_count = 4;
  PackingReport every, last;
  prepare_packing(s, &every, 0.03);
  const std::string key_every = packing_key(s, 0.03);
  s.tap_from_layer = 2;
  prepare_packing(s, &last, 0.03);
  const double one_layer_of_taps = 4 * (1.0 / 30.0 + 0.03);
  std::printf("two layers: %.3f s simulated tapping both, %.3f s the last only (4 taps: %.3f s)\n",
              every.simulated_time, last.simulated_time, one_layer_of_taps);
  EXPECT_GT(every.simulated_time - last.simulated_time, 0.5 * one_layer_of_taps);
  EXPECT_NE(packing_key(s, 0.03), key_every);
  s.tap_from_layer = 1.5;
  EXPECT_THROW(prepare_packing(s, nullptr, 0.03), InputError);
}

TEST(SinkholeTrapdoor, DisplacedHeightAndStageRules) {
  measure::DisplacementGrid g = measure::make_displacement_grid(-0.02, 0.005, 0.01, 0.01, 5, 4);
  for (auto& v : g.valid) v = 1;
  g.w[g.index(2, 0)] = -5e-3;    // x = 0, z = 5 mm
  g.w[g.index(2, 2)] = -1.3e-3;  // x = 0, z = 25 mm
  g.w[g.index(4, 3)] = -9e-3;    // x = 20 mm: outside the gate's half width 10 mm
  EXPECT_DOUBLE_EQ(displaced_height(g, 0.010, 1.2e-3), 0.025);
  g.valid[g.index(2, 2)] = 0;
  EXPECT_DOUBLE_EQ(displaced_height(g, 0.010, 1.2e-3), 0.005);
  EXPECT_DOUBLE_EQ(displaced_height(g, 0.010, 6e-3), 0.0);

  SinkholeSpec s;  // B = 50 mm, threshold 1.2 mm, d_max 3 mm
  std::vector<SinkholeSample> v(5);
  for (int k = 0; k < 5; ++k) v[k].t = 0.01 * k, v[k].surface_centre = 0.05;
  v[2].z_displaced = 0.030;          // above B/2 = 25 mm: stage 2 from t = 0.02
  v[3].surface_settlement = 1.2e-3;  // stage 3 (T_c) at 0.03
  v[4].surface_centre = 0.004;       // below 2 d_max: open channel at 0.04
  const StageTimes st = detect_stages(v, s);
  EXPECT_DOUBLE_EQ(st.stage2, 0.02);
  EXPECT_DOUBLE_EQ(st.stage3, 0.03);
  EXPECT_DOUBLE_EQ(st.stage4, 0.04);
}

TEST(SinkholeTrapdoor, CaseFileErrorsNameTheKey) {
  auto msg = [](const std::string& text) {
    try {
      load_sinkhole_case(text, "bad.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("[sinkhole]\nsoil_hieght = 0.05\n").find("unknown key 'soil_hieght'"), std::string::npos);
  EXPECT_NE(msg("[sinkhole]\ncompaction = \"tamping\"\n").find("compaction must be"), std::string::npos);
  EXPECT_NE(msg("[sinkhole]\ncompaction = \"tap\"\ntap_count = 2.5\n").find("tap_count must be a whole number"),
            std::string::npos);
  EXPECT_NE(msg("[sinkhole]\n[packing]\ntarget_void_ratio = 0.7\n").find("needs at least one"), std::string::npos);
  EXPECT_NE(
      msg("[sinkhole]\n[packing]\ntarget_void_ratio = 0.7\n[[packing.parameter]]\nname = \"mu\"\nlo = 0\nhi = 1\n")
          .find("unknown sinkhole parameter 'mu'"),
      std::string::npos);
  EXPECT_NE(msg("[sinkhole]\ngate_width = 0.4\n").find("gate_width must be less"), std::string::npos);
  // physical ranges (sinkhole_fields()), in [sinkhole] and in every parameter table
  EXPECT_NE(msg("[sinkhole]\nrolling_friction = -0.1\n")
                .find("[sinkhole], key 'rolling_friction': value -0.1 is outside the physical range [0, 10]"),
            std::string::npos);
  EXPECT_NE(msg("[sinkhole]\n[packing]\ntarget_void_ratio = 0.7\n[[packing.parameter]]\nname = \"prep_friction\"\n"
                "lo = 0\nhi = 20\n")
                .find("[[packing.parameter]] #1, key 'hi': value 20 is outside the physical range [0, 10]"),
            std::string::npos);
  EXPECT_NE(msg("[sinkhole]\n[packing]\ntarget_void_ratio = 0.7\n[[packing.parameter]]\nname = \"prep_friction\"\n"
                "lo = 0\nhi = 0.9\nalso = [\"insert_solid_fraction\"]\n")
                .find("key 'also': 'insert_solid_fraction' takes the values of prep_friction, but value 0 is outside"),
            std::string::npos);
  EXPECT_TRUE(is_sinkhole_case("[sinkhole]\n"));
  EXPECT_FALSE(is_sinkhole_case("[simulation]\nseed = 1\n"));
}

// A candidate's friction acts from the re-equilibration on, as a lab sand's does: what a candidate
// measures does not depend on the friction the study was built with (issue 26). Before, the shared
// packing was re-equilibrated at the study's rolling friction (0.3) and a candidate's acted from the
// gate opening only: a PIV twin of the paper's box with mu_r = 0.1 read 0.237 [0.190, 0.285].
TEST(SinkholeTrapdoor, ACandidatesFrictionActsFromTheReequilibrationWhateverTheStudysFriction) {
  SinkholeSpec spec;
  spec.width = 0.060, spec.soil_height = 0.020, spec.gate_width = 0.020, spec.layer_height = 0.020;
  spec.periodic_y = true, spec.max_drain_time = 0.01, spec.threads = 1, spec.seed = 9;
  spec.prep_friction = 0.4, spec.prep_rolling_friction = 0.4;
  const auto measure = [](SinkholeSpec s, double built_with) {
    s.rolling_friction = built_with;
    SinkholeExperiment e(s);         // the study's friction: the packing is made with it
    e.set("rolling_friction", 0.1);  // the candidate
    return e.run(e.prepare({}), {});
  };
  const measure::Measurements lab_like = measure(spec, 0.1), other = measure(spec, 0.3);
  ASSERT_TRUE(lab_like.invalid.empty()) << lab_like.invalid;
  EXPECT_EQ(lab_like.scalars.at("void_ratio"), other.scalars.at("void_ratio"));
  EXPECT_EQ(lab_like.scalars.at("lost_mass_kg"), other.scalars.at("lost_mass_kg"));
  const auto& xa = lab_like.final_state.particles.x;
  const auto& xb = other.final_state.particles.x;
  ASSERT_EQ(xa.size(), xb.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < xa.size(); ++i) differ += xa[i].x != xb[i].x || xa[i].y != xb[i].y || xa[i].z != xb[i].z;
  EXPECT_EQ(differ, 0u) << "the same drainage, bit for bit";
  // and it is the state `demcal run` of the case reaches: the packing re-equilibrated at 0.1
  SinkholeSpec lab = spec;
  lab.rolling_friction = 0.1;
  const double e_lab = measure_packing(lab, prepare_packing(lab)).core.void_ratio;
  EXPECT_NEAR(lab_like.scalars.at("void_ratio"), e_lab, 1e-3);
}
