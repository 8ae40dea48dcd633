// SPDX-License-Identifier: GPL-3.0-or-later
// Derivative-free calibration over named, bounded parameters with NLopt (the only NLopt user).
//
// The objective is a callable that owns its data (DESIGN example 7): it evaluates a candidate and
// returns an Evaluation (objective value, per-seed values); a failing simulation throws
// SimulationError, which is caught here, logged with the parameters and either penalised or turned
// into a clear stop, never a bare "nlopt failure".
//
// Every evaluation goes to an EvaluationStore the moment it finishes. Resuming replays the stored
// evaluations: NLopt is deterministic, so the same config proposes the same candidates, and each
// one found in the store (same parameters) is answered from it without simulating; the first new
// candidate continues the search. A store that does not match (other parameters) is refused.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/evaluation.hpp"

namespace demcal::calib {

using demcal::Evaluation;
using demcal::EvaluationStore;
using demcal::MemoryStore;

struct Parameter {
  std::string name;
  double lo = 0.0, hi = 1.0, initial = 0.5;
};

struct OptimiserSettings {
  std::string algorithm = "bobyqa";  // bobyqa, neldermead, sbplx, cobyla, directl, directl+<local>,
                                     // secant (one parameter; needs `residual`)
  double xtol_abs = 1e-3;            // in parameter units
  double ftol_abs = 0.0;             // in objective units (0 = off)
  int max_evaluations = 30;
  double initial_step = 0.0;     // 0 = 10 % of each range. BOBYQA moves a start that lies
                                 // closer to a bound than its step to bound + step, so there
                                 // the step is cut to that distance (not below 10 % of itself):
                                 // the first evaluation is the given start.
  bool stop_on_failure = false;  // otherwise a failed candidate scores failure_penalty
  double failure_penalty = 1e6;
  // Optional: a non-empty reason returned after an evaluation (replayed ones included) ends the
  // search there (e.g. "the AoR is within tolerance of the target"); it becomes the stop_reason.
  std::function<std::string(const Evaluation&)> stop_when;
  // For "secant": the signed residual of an evaluation (e.g. void ratio - target), whose root is
  // sought. The search starts at the initial value and initial value + step (- step where that
  // leaves the range), extrapolates by secants while the residual keeps its sign and, once the
  // root is bracketed, narrows the bracket by the Illinois variant of regula falsi (never
  // leaving it), so a noisy monotone response is searched safely in a few evaluations.
  std::function<double(const Evaluation&)> residual;
};

struct Progress {
  int index;  // 1-based evaluation number
  int max_evaluations;
  bool replayed;  // answered from the store
  const Evaluation* evaluation;
  double best_objective;
  const std::vector<double>* best_x;
  double elapsed_seconds;
};

struct CalibrationResult {
  std::vector<double> best_x;
  double best_objective = 0.0;
  int evaluations = 0;  // in all, replayed included
  int replayed = 0;
  int failed = 0;
  std::string stop_reason;
};

using Objective = std::function<Evaluation(const std::vector<double>& x)>;

// Throws InputError for bad parameters or settings (naming them), or a store that does not match.
CalibrationResult calibrate(const std::vector<Parameter>& params, const OptimiserSettings& settings,
                            const Objective& objective, EvaluationStore& store,
                            const std::function<void(const Progress&)>& progress = {});

// The known algorithm names, for error messages and --help.
std::string algorithm_names();
// Throws InputError (naming the known ones) unless `name` is an algorithm calibrate() runs: one of
// algorithm_names(), a "global+local" pair of them, or secant.
void check_algorithm(const std::string& name);

}  // namespace demcal::calib
