// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/search.hpp"

#include <cmath>

#include "core/error.hpp"

namespace demcal::engine {

SearchResult search(const std::vector<calib::Parameter>& params, const SearchSettings& settings,
                    const calib::Objective& objective, EvaluationStore& store,
                    const std::function<void(const calib::Progress&)>& progress) {
  SearchResult out;
  if (settings.optimiser.algorithm != "grid") {
    out.result = calib::calibrate(params, settings.optimiser, objective, store, progress);
    return out;
  }
  if (params.size() != 1)
    throw InputError("algorithm \"grid\" fits one parameter; " + std::to_string(params.size()) + " are given");
  const GridFitResult g = grid_fit(params[0], settings.grid_points, settings.optimiser.max_evaluations,
                                   settings.optimiser.xtol_abs, objective, store, progress, settings.lab_realisations);
  calib::CalibrationResult& r = out.result;
  r.evaluations = g.evaluations, r.replayed = g.replayed, r.failed = g.failed, r.stop_reason = g.stop_reason;
  r.best_objective = INFINITY;
  for (const auto& e : store.evaluations())
    if (!e.failed && e.objective < r.best_objective) r.best_objective = e.objective, r.best_x = e.x;
  out.grid = g;
  return out;
}

}  // namespace demcal::engine
