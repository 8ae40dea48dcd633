// SPDX-License-Identifier: GPL-3.0-or-later
#include <chrono>
#include <cmath>
#include <optional>

#include "core/error.hpp"
#include "engine/joint_study.hpp"

namespace demcal::engine {

namespace {

engine::SeedEvaluatorSettings with_store(engine::SeedEvaluatorSettings s, const std::string& dir) {
  s.packing_dir = dir;
  return s;
}

}  // namespace

Engine::Engine(const JointStudy& study, const std::string& packing_dir)
    : study_(study), seeds_(with_store(study.evaluation, study.reuse_packings ? packing_dir : "")) {}

calib::Evaluation Engine::evaluate(const std::vector<std::string>& names, const std::vector<double>& x,
                                   const std::function<void(const engine::RunStatus&)>& status,
                                   const CandidateOptions& options) const {
  const auto t0 = std::chrono::steady_clock::now();
  calib::Evaluation e;
  e.x = x;
  std::optional<engine::SeedEvaluator> own_seeds;
  if (!options.seeds.empty()) {
    engine::SeedEvaluatorSettings es = seeds_.settings();
    es.seeds = options.seeds;
    own_seeds.emplace(es);
  }
  const engine::SeedEvaluator& evaluator = own_seeds ? *own_seeds : seeds_;
  e.seeds = evaluator.settings().seeds;
  std::map<std::string, std::vector<engine::SeedRun>> runs;
  std::string failures;
  for (const auto& [name, base] : study_.experiments) {
    std::unique_ptr<experiments::Experiment> ex = base->clone();
    const FieldSchema inputs = ex->inputs();
    for (std::size_t k = 0; k < names.size(); ++k)
      for (const FieldInfo& f : inputs)
        if (f.name == names[k]) ex->set(names[k], x[k]);
    for (const Term& t : study_.terms)
      if (t.experiment == name && !t.objective->frames().times.empty()) ex->request_frames(t.objective->frames());
    auto& r = runs[name] = evaluator.evaluate(*ex, status);
    if (options.runs) options.runs(name, r);
    const std::string f = engine::gather_failures(r);
    if (!f.empty()) failures += (failures.empty() ? "" : "; ") + name + ": " + f;
    const std::string n = engine::gather_notes(r);
    if (!n.empty()) e.notes += (e.notes.empty() ? "" : "; ") + name + ": " + n;
    for (const std::string& m : ex->measurement_names()) e.measurements[name + "." + m] = engine::per_seed(r, m);
    e.measurements[name + ".particle_steps"] = engine::per_seed(r, "particle_steps");
  }
  if (!failures.empty()) throw SimulationError(failures, 0);
  double total = 0, noise2 = 0;
  std::vector<double> seed_misfit;  // each seed's own weighted misfit (calib/minimum_fit.hpp)
  for (std::size_t i = 0; i < study_.terms.size(); ++i) {
    const Term& t = study_.terms[i];
    std::vector<const measure::Measurements*> seeds;
    for (const auto& r : runs.at(t.experiment)) seeds.push_back(&r.measurements);
    const objectives::TermValue v = (*t.objective)(seeds);
    const std::string tag = "term" + std::to_string(i + 1);
    e.measurements[tag + ".misfit"] = {v.misfit};
    e.measurements[tag + "." + t.objective->measurement()] = v.per_seed;
    for (const auto& [part, value] : v.parts) e.measurements[tag + ".part." + part] = {value};
    for (const auto& [part, values] : v.parts_per_seed) e.measurements[tag + ".part." + part + ".per_seed"] = values;
    if (i == 0) e.values = v.per_seed;
    if (seed_misfit.empty()) seed_misfit.assign(v.per_seed_misfit.size(), 0.0);
    for (std::size_t k = 0; k < std::min(seed_misfit.size(), v.per_seed_misfit.size()); ++k)
      seed_misfit[k] += t.weight * v.per_seed_misfit[k];
    total += t.weight * v.misfit;
    const double n = t.weight * t.objective->misfit_noise(v);
    noise2 += n * n;
  }
  e.objective = total;
  e.measurements["noise"] = {std::sqrt(noise2)};
  e.measurements["seed_misfit"] = seed_misfit;
  e.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

}  // namespace demcal::engine
