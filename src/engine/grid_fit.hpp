// SPDX-License-Identifier: GPL-3.0-or-later
// The one-parameter fit of the calibration engine that survives the noise of a misfit with a
// floor (engine/joint_study.hpp, algorithm "grid"): the misfit at `points` values evenly spread over
// [lo, hi], then, while the budget lasts, at the minimiser of the parabola through the evaluations
// nearest the best one (calib/minimum_fit); the answer is the fitted minimiser with the range whose
// fitted misfit lies within 1.96 noise of the minimum, or "not identified". Every evaluation goes to
// the store the moment it finishes; a resumed run answers the same sequence from it.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "calib/minimum_fit.hpp"
#include "calib/optimiser.hpp"

namespace demcal::engine {

struct GridFitResult {
  calib::MinimumFit fit;             // the answer; its interval counts the lab's realisation (lab_realisations > 0)
  calib::MinimumFit simulation_fit;  // the interval from the simulations' misfit noise alone
  calib::RealisationSpread lab;      // each seed's own answer and their spread
  int evaluations = 0, replayed = 0, failed = 0;
  std::string stop_reason;
};

// `objective` evaluates one value (throws SimulationError for a failed one, logged as failed);
// the evaluation's measurements["noise"] is the noise of its objective.
GridFitResult grid_fit(const calib::Parameter& p, int points, int budget, double xtol,
                       const std::function<calib::Evaluation(const std::vector<double>&)>& objective,
                       EvaluationStore& store, const std::function<void(const calib::Progress&)>& progress = {},
                       int lab_realisations = 1);

// The fit of evaluations already made: the simulations' one, each seed's own answers (from the
// evaluations' "seed_misfit") and the answer whose interval counts the lab's realisation.
GridFitResult fit_evaluations(const std::vector<calib::Evaluation>& done, const calib::Parameter& p,
                              int lab_realisations);

}  // namespace demcal::engine
