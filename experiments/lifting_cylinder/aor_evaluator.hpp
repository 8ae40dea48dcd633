// SPDX-License-Identifier: GPL-3.0-or-later
// The angle of repose of one parameter set with K random packings (seeds): the lifting-cylinder
// view of the one multi-seed evaluator (experiments/evaluator.hpp), used by `demcal calibrate`
// and `demcal sweep` of a study file. Cores, packing re-use and failures: see evaluator.hpp (why
// re-use across a friction calibration is valid: lifting_cylinder.hpp).
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "experiments/evaluator.hpp"
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"

namespace demcal::experiments {

enum class AorEstimator { Profile, Cone, Silhouette };
AorEstimator parse_estimator(const std::string& name);  // InputError naming the known ones
const char* estimator_name(AorEstimator e);
double pick(const measure::AngleOfRepose& a, AorEstimator e);

struct AorEvaluatorSettings {
  std::vector<std::uint64_t> seeds = {1, 2};
  AorEstimator estimator = AorEstimator::Silhouette;
  int threads_per_run = 1;
  int parallel_runs = 0;           // 0 = cores / threads_per_run (at least 1)
  std::string packing_dir;         // empty: no packing re-use
  bool spread_over_ranks = false;  // see SeedEvaluatorSettings (demcal calibrate under mpirun)
};

struct SeedOutcome {
  std::uint64_t seed = 0;
  bool failed = false;
  std::string message;  // why it failed
  std::string notes;    // a packing that could not be read (made again) or saved; the result stands
  bool packing_reused = false;
  double aor_deg = 0.0;          // the chosen estimator
  LiftingCylinderResult result;  // empty where the seed ran on another MPI rank (ran_here false)
  bool ran_here = true;
  std::map<std::string, double> measurements;  // every measurement (all three estimators)
  double wall_seconds = 0.0;
};

// The seeds' notes (packings not read or not saved), "" when there are none.
std::string gather_notes(const std::vector<SeedOutcome>& outcomes);
// The seeds and per-seed angles of an evaluation's outcomes (NaN where a seed failed); returns the
// failures as "seed S: why; ..." ("" when none failed).
std::string gather_outcomes(const std::vector<SeedOutcome>& outcomes, std::vector<std::uint64_t>& seeds,
                            std::vector<double>& values);
// Every measurement per seed (NaN where a seed failed), for Evaluation::measurements.
std::map<std::string, std::vector<double>> gather_measurements(const std::vector<SeedOutcome>& outcomes);

class AorEvaluator {
 public:
  explicit AorEvaluator(AorEvaluatorSettings s);
  // Runs every seed of `spec` (its seed field is replaced). Failed seeds are reported, not thrown.
  // `status` is called from the worker threads (serialised by a lock) about every 0.05 s simulated.
  std::vector<SeedOutcome> evaluate(const LiftingCylinderSpec& spec,
                                    const std::function<void(const RunStatus&)>& status = {}) const;
  const AorEvaluatorSettings& settings() const { return s_; }
  int concurrent_runs() const { return seeds_.concurrent_runs(); }

 private:
  AorEvaluatorSettings s_;
  SeedEvaluator seeds_;
};

}  // namespace demcal::experiments
