// SPDX-License-Identifier: GPL-3.0-or-later
// The config of an angle-of-repose study: `demcal calibrate` and `demcal sweep` read the same file.
//
//   [test]          lifting-cylinder inputs by name (lifting_cylinder/lifting_cylinder.hpp lifting_cylinder_fields():
//                   diameter, fill_height, scale, lift_speed, friction, rolling_friction, ...; SI
//                   units); unset keys keep the defaults of lifting_cylinder.hpp
//   [evaluation]    seeds = [1, 2] (K packings per candidate), estimator = "silhouette" | "profile"
//                   | "cone", threads_per_run = 1, parallel_runs = 0 (0 = cores / threads),
//                   reuse_packings = true
//   [calibration]   objective = "angle_of_repose", algorithm (calib::algorithm_names(); default
//                   "secant" where every stage fits one parameter, else "cobyla"),
//                   max_evaluations, tolerance_deg (stop when |mean AoR - target| <= it; raised to
//                   the measured standard error if set below it), xtol (parameter units),
//                   initial_step, stop_on_failure, failure_penalty, target_aor (deg, for a single stage),
//                   final_seeds = 4 (a one-parameter stage ends with final evaluations: the value
//                   nearest the fitted root gets seeds up to this many, the [evaluation] seeds and
//                   more, then more while it is noisy or new values at the root; 0 = none),
//                   target_standard_error (deg: the lab angle's standard error, where the lab
//                   repeated its test; given, the target counts as exact but for it),
//                   lab_realisations = 1 (the target is one pile: the interval counts that pile's
//                   own realisation spread, the seed-level spread at the answer; N: the mean of N
//                   piles; 0: exact; default 0 where target_standard_error is given), confidence = 0.95 (of the
//                   interval of the fitted value: calib/root_fit, Fieller's inverse prediction),
//                   target_photo = "pile.png" (instead of target_aor: the angle measured on the lab's
//                   side photograph, relative to this file, with [photo])
//   [photo]         m_per_px, or scale_points = [x1, y1, x2, y2] px and scale_distance (m);
//                   floor_line = [x1, y1, x2, y2] px; dark_pile = true; grain_diameter (m, default
//                   the mean of d_min and d_max: the lab's grains); band_lo = 0.2, band_hi = 0.8
//                   (piv/pile_photo.hpp: how the photo is measured)
//   [[parameter]]   name (a [test] key), lo, hi, initial: the bounded parameters a stage may fit
//   [[stage]]       name, target_aor, fit = ["friction", ...], set = { rolling_friction = 0.0 }:
//                   stages run in order; the values fitted by a stage are kept by the later ones,
//                   what it sets holds for it alone. A one-parameter stage after others carries
//                   their intervals into its own, and two such stages are also fitted jointly
//                   (engine/stage_chain_run.hpp).
//                   Without [[stage]], one stage fits every [[parameter]] to [calibration].target_aor.
//   [sweep]         set = { ... }; [[sweep.axis]] parameter, values = [...]: the grid of all
//                   combinations of the axes' values; or points = "points.csv" (relative to this
//                   file: a header of [test] names, one line per point; io/field_reader.hpp)
//   [size_bridge]   diameters = [0.045, 0.060] (m, larger cylinders than the fit's), lab_diameter =
//                   0.100 (m), seeds = the [evaluation] seeds, verify_at_lab_size = false: after a
//                   one-parameter fit, the fitted value runs at each diameter (fill height scaled
//                   with D), the angle is fitted against d_mean / D and extrapolated to the lab's
//                   cylinder, and the parameter corrected for the size (engine/size_bridge_run.hpp);
//                   target_half_width = 0 (> 0: more seeds until the simulations' part of the
//                   bridged value's 95 % half-width is within it), max_particle_steps = 1e12 (its
//                   budget), more_diameters = [] (sizes it may add, up to lab_diameter),
//                   verify_seeds = 2 (the lab's cylinder at the bridged value)
//   [sensitivity]   methods = ["morris", "sobol"] (either or both), response = "aor" (the
//                   [evaluation] estimator's angle, mean over the seeds), trajectories = 6 and
//                   levels = 4 (Morris: r (k + 1) runs), samples = 0 (Sobol N: N (k + 2) runs;
//                   required with "sobol"), design_seed = 1, bootstrap = 1000, confidence = 0.95,
//                   surrogate = true (quadratic response surface over all points), set = { ... };
//                   [[sensitivity.parameter]] name (a [test] key), lo, hi, log = false.
//                   Or points = "points.csv" instead of methods: the listed points (a header of
//                   the parameters' names; each value within lo..hi) analysed by the surface.
//                   The same table in a sinkhole case file (experiments/sinkhole_trapdoor) varies
//                   [sinkhole] fields; its responses are "critical_time" (T_c, s),
//                   "void_ratio" (of the core region; packing only) and "piv_misfit" (the
//                   [calibrate] objective: a drainage of its packing), and it takes parallel_runs
//                   and threads_per_run itself
//   [output]        directory
#pragma once
#include <cstdint>
#include <functional>
#include <toml++/toml.h>
#include <map>
#include <string>
#include <vector>

#include "calib/optimiser.hpp"
#include "calib/sensitivity.hpp"
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"

namespace demcal::engine {

using experiments::LiftingCylinderSpec;

struct StudyStage {
  std::string name;
  double target_aor = 29.0;
  std::vector<std::string> fit;
  std::map<std::string, double> set;
};

struct SweepAxis {
  std::string parameter;
  std::vector<double> values;
};

struct SensitivitySettings {
  bool present = false;
  bool morris = false, sobol = false;
  std::string response = "aor";
  int trajectories = 6, levels = 4;
  std::size_t samples = 0;
  std::uint64_t design_seed = 1;
  int bootstrap = 1000;
  double confidence = 0.95;
  bool surrogate = true;
  int parallel_runs = 0, threads_per_run = 1;  // sinkhole cases (a study file takes these from [evaluation])
  std::vector<calib::SensitivityParameter> parameters;
  std::map<std::string, double> set;
  // points = "points.csv": the listed points (each in the parameters' order) replace the Morris and
  // Saltelli designs, and the analysis is the quadratic response surface with its Sobol indices.
  std::vector<std::vector<double>> points;
  std::string points_file;
};

struct SizeBridgeSettings {
  bool present = false;
  std::vector<double> diameters;  // m, the larger cylinders the fitted value runs in
  double lab_diameter = 0.100;    // m
  std::vector<std::uint64_t> seeds;
  bool verify_at_lab_size = false;  // also run the lab's cylinder itself at the bridged value
  int verify_seeds = 2;             // its seeds (the bridge's, continued where it has fewer)
  // Adaptive seeds (issue 28 item 1): while the simulations' part of the bridged value's 95 %
  // half-width exceeds target_half_width (> 0; 0: the sizes run once), more seeds run where they
  // narrow it most per particle-step, among the sizes run and more_diameters, until the bridge's
  // runs have taken max_particle_steps (a count, not hours, so that a run is reproducible from its
  // config: 1e12 is about 21 h at 13 M particle-steps/s, 2 cores here).
  double target_half_width = 0.0;
  double max_particle_steps = 1e12;
  std::vector<double> more_diameters;  // m
};

struct StudyConfig {
  std::string source, text;
  LiftingCylinderSpec test;
  // evaluation
  std::vector<std::uint64_t> seeds = {1, 2};
  std::string estimator = "silhouette";
  int threads_per_run = 1, parallel_runs = 0;
  bool reuse_packings = true;
  // calibration
  std::string objective = "angle_of_repose";
  calib::OptimiserSettings optimiser;
  double tolerance_deg = 0.5;
  int final_seeds = 4;                 // seeds at the final point of a one-parameter stage (0: none)
  double target_standard_error = 0.0;  // deg, the target's measurement error s_m (given, or a photograph's own)
  bool target_standard_error_given = false;
  // The target is the mean of this many lab realisations (piles), each scattering like one simulated
  // seed (calib/root_fit.hpp): 1 by default, 0 where the study gives target_standard_error (a lab
  // that repeated its test gives its mean's standard error), or as given.
  int lab_realisations = 1;
  double confidence = 0.95;  // of the fitted value's interval
  std::string target_photo;  // the lab photograph the target angle was measured on ("": none)
  std::string target_note;   // what was measured on it, for the outputs
  std::vector<calib::Parameter> parameters;
  std::vector<StudyStage> stages;
  // sweep
  std::vector<SweepAxis> sweep_axes;  // with sweep_points: the list's columns (values empty)
  std::map<std::string, double> sweep_set;
  std::vector<std::vector<double>> sweep_points;  // [sweep] points = "file.csv": the list, in order
  std::string sweep_points_file;
  SensitivitySettings sensitivity;
  SizeBridgeSettings size_bridge;
  std::string output_dir = "out/study";
};

// Sets the [test] field `name` of spec; InputError naming the known fields otherwise.
void set_test_field(LiftingCylinderSpec& spec, const std::string& name, double value);
double get_test_field(const LiftingCylinderSpec& spec, const std::string& name);

StudyConfig load_study_text(const std::string& text, const std::string& source);

// A [sensitivity] table (the keys above) of any test: `responses` are the names the test measures
// (the first is the default); the parameters are inputs of `fields` (io/field_reader). `source` is
// the config file's path (a points file is relative to it), `where` names the table in messages.
SensitivitySettings parse_sensitivity(const toml::table& t, const std::string& source, const std::string& where,
                                      const std::vector<std::string>& responses, const FieldSchema& fields,
                                      const std::string& what);
StudyConfig load_study_file(const std::string& path);

// The default calibration compiled into the binary: experiments/lifting_cylinder/calibrate_mu_r.toml.
const std::string& default_study_text();
inline const char* kDefaultStudySource = "<embedded default: experiments/lifting_cylinder/calibrate_mu_r.toml>";

// The seeds of a one-parameter stage's final point: the [evaluation] seeds, then the numbers after
// the largest of them, up to final_seeds ([evaluation] seeds = [11, 12] and final_seeds = 4: 11, 12,
// 13, 14). A study's seeds are never mixed with another study's low numbers: the default job's are
// 1-6, so a repeat on seeds 11, 12 shares none of them (issue 30 item 16).
std::vector<std::uint64_t> final_seed_list(const StudyConfig& c);
// `count` seed numbers not in `used`: the final seeds first, then the numbers after the largest
// seed used or listed.
std::vector<std::uint64_t> more_seeds(const StudyConfig& c, const std::vector<std::uint64_t>& used, std::size_t count);

}  // namespace demcal::engine
