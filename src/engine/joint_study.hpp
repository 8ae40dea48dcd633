// SPDX-License-Identifier: GPL-3.0-or-later
// The one calibration engine: a study of weighted objectives over one or several experiments,
// sharing the parameters it fits (e.g. the rolling friction of a lifting-cylinder angle and of a
// sinkhole PIV field). `demcal calibrate` runs a study file that has [[objective]] tables with it.
//
//   [experiment.<name>]   an experiment of experiments/experiment.cpp's registry (lifting_cylinder,
//                         sinkhole) with its inputs by name (SI units, physical ranges checked when
//                         read) and its options (lifting_cylinder: contact_model; sinkhole:
//                         periodic_y, compaction)
//   [evaluation]          seeds = [1, 2] (K packings per candidate and experiment, the same seeds
//                         for every candidate: common random numbers), threads_per_run = 1,
//                         parallel_runs = 0, reuse_packings = true
//   [[objective]]         kind (objectives/registry: angle_of_repose, measurement, piv_field),
//                         experiment, weight = 1, and per kind: measurement, target, scale
//                         (measurement kinds); measured = [files], times = [s], x/y/u/v/valid
//                         column names, units, y_down, both_components, window (piv_field),
//                         frame_weights = [one per time], zone_edges = [a, b] (m, |x| from the
//                         gate's centre; default B/2 and 3B/2 on the sinkhole), zone_weights =
//                         [gate, flanks, outside] (objectives/piv_field.hpp: the weighted misfit),
//                         zncc_weights = false (true: each subset weighted by the lab PIV's own
//                         noise, from the measured files' `zncc` column, or the one named by zncc)
//   [calibration]         algorithm ("grid", the default for one parameter; "bobyqa", the
//                         default for several; any NLopt algorithm of calib), max_evaluations = 12,
//                         lab_realisations = 1 (below),
//                         grid_points = 7, xtol = 1e-3, initial_step, failure_penalty = 1e4.
//                         "grid": the misfit at grid_points values spread over [lo, hi], then at
//                         the minimiser of a parabola through the points nearest the best one
//                         until the budget is spent; the answer is that minimiser with the range
//                         whose fitted misfit lies within 1.96 noise of the minimum
//                         (calib/minimum_fit.hpp), or "not identified"; lab_realisations = 1: the
//                         lab's data are one realisation (one pile, one PIV sequence), and the
//                         interval counts its spread, measured from the seeds each fitted alone
//                         (calib/minimum_fit.hpp, realisation_spread); N: the mean of N lab tests;
//                         0: the lab's data treated as exact
//   [[parameter]]         name, lo, hi, initial: an input of at least one of the experiments; it is
//                         set in every experiment that has it; lo and hi within each one's range
//   [output]              directory; known_value: where the data were made with a known value of
//                         the one parameter (a twin experiment), that value is drawn on the misfit
//                         picture and result.toml says whether the interval holds it (never fitted)
//
// The misfit of a candidate x: sum_i weight_i term_i(x), each term on the K seeds of its
// experiment (objectives/objective.hpp for each term's formula). A seed that fails fails the
// candidate (logged with its message; it scores failure_penalty).
#pragma once
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "calib/optimiser.hpp"
#include "engine/evaluator.hpp"
#include "experiments/experiment.hpp"
#include "engine/sinkhole_case.hpp"
#include "engine/study_config.hpp"
#include "objectives/objective.hpp"

namespace demcal::engine {

struct Term {
  std::string kind, experiment;
  double weight = 1.0;
  std::shared_ptr<const objectives::Objective> objective;
};

struct JointStudy {
  std::string source, text;
  std::map<std::string, std::shared_ptr<const experiments::Experiment>> experiments;  // by registry name
  std::vector<Term> terms;
  engine::SeedEvaluatorSettings evaluation;
  bool reuse_packings = true;
  calib::OptimiserSettings optimiser;
  int grid_points = 7;
  int lab_realisations = 1;  // [calibration] lab_realisations: the measured data average this many lab tests
  std::vector<calib::Parameter> parameters;
  std::string output_dir = "out/joint";
  double known_value = NAN;  // [output] known_value (NaN: none)
  std::string note;          // what the reader should know of the study's form (printed, and in result.toml)
};

// True when the TOML text has [[objective]] tables (how `demcal calibrate` tells the engine's
// studies from the older single-test files).
bool is_joint_study(const std::string& text);
JointStudy load_joint_study(const std::string& text, const std::string& source);  // InputError

// A sinkhole case's [calibrate] (engine/sinkhole_case.hpp), the older form
// of a PIV-field fit, as a study of this engine: the case's [sinkhole] as the sinkhole experiment
// draining the [calibrate] packing file (every candidate drains the same packing), one piv_field
// objective on the measured fields, the case's seed, the [calibrate] search and parameters.
// `set`: further [sinkhole] fields (a sensitivity study's); threads > 0: the run's thread count.
JointStudy case_calibration_study(const engine::SinkholeCase& c, int threads,
                                  const std::map<std::string, double>& set = {});

// The older single-test form of `demcal calibrate` ([test] + [evaluation] + [calibration],
// engine/study_config.hpp) as a study of this engine: the lifting-cylinder experiment at `base`
// (a stage's inputs: [test] with the stage's `set` and the earlier stages' answers), one
// angle_of_repose objective on the study's estimator against `target_aor`, the study's seeds and
// threads, each seed on its own MPI rank under mpirun (every rank runs the search in lockstep).
JointStudy single_test_study(const StudyConfig& c, const experiments::LiftingCylinderSpec& base, double target_aor);
// Its seeds' settings alone: [evaluation]'s seeds, threads and parallel runs, spread over MPI ranks.
engine::SeedEvaluatorSettings single_test_evaluation(const StudyConfig& c);

// What one candidate may run differently from the study's [evaluation] (demcal calibrate's final
// evaluations and size bridge).
struct CandidateOptions {
  std::vector<std::uint64_t> seeds;  // non-empty: these seeds instead of the study's
  // called with each experiment's seed runs before they are reduced to the evaluation (e.g. to
  // keep the first seed's final state)
  std::function<void(const std::string& experiment, const std::vector<engine::SeedRun>&)> runs;
};

// Evaluates candidates of a study: thread-safe and const (candidates may run side by side).
class Engine {
 public:
  Engine(const JointStudy& study, const std::string& packing_dir);
  // The candidate's Evaluation: objective = the weighted sum; values = the first term's per-seed
  // values; measurements: "<experiment>.<name>" per seed for every scalar measured, and per term
  // "term<i>.misfit" and "term<i>.<measurement>" (per seed), and "noise": the standard error of
  // the weighted sum, sqrt(sum_i (w_i s_i)^2) from each term's misfit_noise. Throws
  // SimulationError naming the failed seeds.
  calib::Evaluation evaluate(const std::vector<std::string>& names, const std::vector<double>& x,
                             const std::function<void(const engine::RunStatus&)>& status = {},
                             const CandidateOptions& options = {}) const;
  const engine::SeedEvaluator& evaluator() const { return seeds_; }

 private:
  const JointStudy& study_;
  engine::SeedEvaluator seeds_;
};

}  // namespace demcal::engine
