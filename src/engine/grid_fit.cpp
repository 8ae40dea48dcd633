// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/grid_fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.hpp"

namespace demcal::engine {

namespace {

calib::MinimumFit fit_of(const std::vector<Evaluation>& done, const calib::Parameter& p) {
  std::vector<calib::MisfitPoint> pts;
  for (const auto& e : done) {
    if (e.failed) continue;
    const auto n = e.measurements.find("noise");
    pts.push_back({e.x[0], e.objective, n != e.measurements.end() && !n->second.empty() ? n->second[0] : 0.0});
  }
  return calib::fit_minimum(pts, p.lo, p.hi);
}

}  // namespace

GridFitResult fit_evaluations(const std::vector<Evaluation>& done, const calib::Parameter& p, int lab_realisations) {
  GridFitResult r;
  r.simulation_fit = fit_of(done, p);
  std::vector<std::vector<calib::MisfitPoint>> per_seed;
  for (const auto& e : done) {
    const auto m = e.measurements.find("seed_misfit");
    if (e.failed || m == e.measurements.end()) continue;
    if (per_seed.size() < m->second.size()) per_seed.resize(m->second.size());
    for (std::size_t k = 0; k < m->second.size(); ++k) per_seed[k].push_back({e.x[0], m->second[k], 0.0});
  }
  r.lab = calib::realisation_spread(per_seed, p.lo, p.hi, lab_realisations);
  r.fit = lab_realisations > 0 ? calib::with_lab_realisation(r.simulation_fit, r.lab, p.lo, p.hi) : r.simulation_fit;
  return r;
}

GridFitResult grid_fit(const calib::Parameter& p, int points, int budget, double xtol,
                       const std::function<calib::Evaluation(const std::vector<double>&)>& objective,
                       EvaluationStore& store, const std::function<void(const calib::Progress&)>& progress,
                       int lab_realisations) {
  if (points < 3) throw InputError("grid fit: grid_points must be >= 3");
  GridFitResult r;
  std::vector<Evaluation> done;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> best_x;
  double best = INFINITY;
  auto run = [&](double x) {
    Evaluation e;
    const std::size_t k = done.size();
    const bool replayed = k < store.evaluations().size();
    if (replayed) {
      e = store.evaluations()[k];
      if (e.x.size() != 1 || std::fabs(e.x[0] - x) > 1e-12 * std::max(1.0, std::fabs(x)))
        throw InputError("the evaluation log does not match this study's grid (evaluation " + std::to_string(k + 1) +
                         "): resume with the same config");
    } else {
      const auto t = std::chrono::steady_clock::now();
      try {
        e = objective({x});
      } catch (const SimulationError& err) {
        e = {};
        e.failed = true, e.message = err.what();
      }
      e.x = {x};
      e.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
      store.append(e);
    }
    done.push_back(e);
    ++r.evaluations, r.replayed += replayed, r.failed += e.failed;
    if (!e.failed && e.objective < best) best = e.objective, best_x = {x};
    if (progress)
      progress({r.evaluations, budget, replayed, &done.back(), best, &best_x,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
  };
  const int n = std::min(points, budget);
  for (int i = 0; i < n; ++i) run(p.lo + (p.hi - p.lo) * i / (n - 1));
  r.stop_reason = "the evaluation budget is spent";
  while (r.evaluations < budget) {
    const calib::MinimumFit f = fit_of(done, p);
    if (!f.ok || !(f.c2 > 0)) {
      r.stop_reason = "the misfit has no fitted minimum to refine (" + f.note + ")";
      break;
    }
    double nearest = INFINITY;
    for (const auto& e : done) nearest = std::min(nearest, std::fabs(e.x[0] - f.x));
    if (nearest <= xtol) {
      r.stop_reason = "the fitted minimiser is within xtol of an evaluated value";
      break;
    }
    run(f.x);
  }
  GridFitResult f = fit_evaluations(done, p, lab_realisations);
  f.evaluations = r.evaluations, f.replayed = r.replayed, f.failed = r.failed, f.stop_reason = r.stop_reason;
  return f;
}

}  // namespace demcal::engine
