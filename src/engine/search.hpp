// SPDX-License-Identifier: GPL-3.0-or-later
// The one search loop of every calibration (`demcal calibrate` in all its forms, a sinkhole case's
// packing fit): the method named by the study's algorithm, every evaluation logged in the store
// the moment it finishes, a resumed run answered from it.
//   "grid"     one parameter against a misfit with a noise floor (engine/grid_fit.hpp): the
//              answer is the fitted minimiser with its interval, or "not identified"
//   "secant"   one parameter, the root of a signed residual (settings.residual; calib/optimiser.hpp)
//   otherwise  an NLopt algorithm of calib/optimiser.hpp on the objective
#pragma once
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "calib/optimiser.hpp"
#include "engine/grid_fit.hpp"

namespace demcal::engine {

struct SearchSettings {
  SearchSettings(calib::OptimiserSettings o, int points = 7, int lab = 1)
      : optimiser(std::move(o)), grid_points(points), lab_realisations(lab) {}
  calib::OptimiserSettings optimiser;
  int grid_points = 7;       // "grid": the evenly spread first values
  int lab_realisations = 1;  // "grid": the lab tests the measured data average (engine/grid_fit.hpp)
};

struct SearchResult {
  calib::CalibrationResult result;    // best_x, best_objective, the counts and the stop reason
  std::optional<GridFitResult> grid;  // "grid": the fitted minimiser and its intervals
};

SearchResult search(const std::vector<calib::Parameter>& params, const SearchSettings& settings,
                    const calib::Objective& objective, EvaluationStore& store,
                    const std::function<void(const calib::Progress&)>& progress = {});

}  // namespace demcal::engine
