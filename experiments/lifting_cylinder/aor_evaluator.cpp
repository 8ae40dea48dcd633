// SPDX-License-Identifier: GPL-3.0-or-later
#include "experiments/lifting_cylinder/aor_evaluator.hpp"

#include <any>
#include <limits>

#include "core/error.hpp"

namespace demcal::experiments {

AorEstimator parse_estimator(const std::string& n) {
  if (n == "profile") return AorEstimator::Profile;
  if (n == "cone") return AorEstimator::Cone;
  if (n == "silhouette") return AorEstimator::Silhouette;
  throw InputError("unknown angle-of-repose estimator '" + n + "' (known: profile, cone, silhouette)");
}

const char* estimator_name(AorEstimator e) {
  switch (e) {
    case AorEstimator::Profile:
      return "profile";
    case AorEstimator::Cone:
      return "cone";
    default:
      return "silhouette";
  }
}

double pick(const measure::AngleOfRepose& a, AorEstimator e) {
  switch (e) {
    case AorEstimator::Profile:
      return a.profile.mean_deg;
    case AorEstimator::Cone:
      return a.cone.mean_deg;
    default:
      return a.silhouette.mean_deg;
  }
}

std::string gather_outcomes(const std::vector<SeedOutcome>& outcomes, std::vector<std::uint64_t>& seeds,
                            std::vector<double>& values) {
  std::string failures;
  for (const auto& o : outcomes) {
    seeds.push_back(o.seed);
    values.push_back(o.failed ? std::numeric_limits<double>::quiet_NaN() : o.aor_deg);
    if (o.failed) failures += (failures.empty() ? "" : "; ") + ("seed " + std::to_string(o.seed) + ": " + o.message);
  }
  return failures;
}

std::string gather_notes(const std::vector<SeedOutcome>& outcomes) {
  std::string notes;
  for (const auto& o : outcomes)
    if (!o.notes.empty()) notes += (notes.empty() ? "" : "; ") + ("seed " + std::to_string(o.seed) + ": " + o.notes);
  return notes;
}

std::map<std::string, std::vector<double>> gather_measurements(const std::vector<SeedOutcome>& outcomes) {
  std::map<std::string, std::vector<double>> m;
  for (std::size_t k = 0; k < outcomes.size(); ++k)
    for (const auto& [name, v] : outcomes[k].measurements) {
      auto& row = m[name];
      row.resize(outcomes.size(), std::numeric_limits<double>::quiet_NaN());
      if (!outcomes[k].failed) row[k] = v;
    }
  return m;
}

namespace {
SeedEvaluatorSettings seed_settings(const AorEvaluatorSettings& s) {
  return {.seeds = s.seeds,
          .threads_per_run = s.threads_per_run,
          .parallel_runs = s.parallel_runs,
          .packing_dir = s.packing_dir,
          .spread_over_ranks = s.spread_over_ranks};
}
}  // namespace

AorEvaluator::AorEvaluator(AorEvaluatorSettings s) : s_(std::move(s)), seeds_(seed_settings(s_)) {}

std::vector<SeedOutcome> AorEvaluator::evaluate(const LiftingCylinderSpec& spec,
                                                const std::function<void(const RunStatus&)>& status) const {
  const std::vector<SeedRun> runs = seeds_.evaluate(LiftingCylinderExperiment(spec), status);
  std::vector<SeedOutcome> out;
  for (const SeedRun& r : runs) {
    SeedOutcome o;
    o.seed = r.seed, o.failed = r.failed, o.message = r.message, o.notes = r.notes;
    o.packing_reused = r.packing_reused, o.wall_seconds = r.wall_seconds;
    if (const auto* res = std::any_cast<LiftingCylinderResult>(&r.measurements.detail)) {
      o.result = *res;
      o.aor_deg = pick(res->aor, s_.estimator);
    } else if (const auto it = r.measurements.scalars.find(std::string("aor_") + estimator_name(s_.estimator) + "_deg");
               it != r.measurements.scalars.end()) {
      o.aor_deg = it->second;  // measured on another MPI rank: the scalars only
    }
    o.ran_here = r.ran_here;
    o.measurements = r.measurements.scalars;
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace demcal::experiments
