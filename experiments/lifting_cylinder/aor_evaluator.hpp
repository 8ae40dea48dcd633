// Evaluates the angle of repose of one parameter set with K random packings (seeds), the unit of
// work of `demcal calibrate` and `demcal sweep`.
//
// Cores: the K seeds run as independent simulations, `parallel_runs` at a time, each with
// `threads_per_run` OpenMP threads (default 1 thread and as many runs as cores: independent runs
// scale better than threads on a small pile, and a result then depends only on the config, not on
// the machine's core count, since a run's bits depend on its thread count).
//
// Packings: with a packing directory, each seed's filled and settled cylinder is saved there
// (HDF5 checkpoint) with its packing_key() text, and re-used by a later evaluation only when that
// text is identical (see lifting_cylinder.hpp for why re-use is valid); otherwise it is made anew.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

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
  int parallel_runs = 0;    // 0 = cores / threads_per_run (at least 1)
  std::string packing_dir;  // empty: no packing re-use
};

struct SeedOutcome {
  std::uint64_t seed = 0;
  bool failed = false;
  std::string message;  // why it failed
  std::string notes;    // a packing that could not be read (made again) or saved; the result stands
  bool packing_reused = false;
  double aor_deg = 0.0;  // the chosen estimator
  LiftingCylinderResult result;
  double wall_seconds = 0.0;
};

// Live state of one run, for progress lines: stage name and simulated time.
struct RunStatus {
  std::uint64_t seed;
  std::string stage;
  double time;
};

// The seeds' notes (packings not read or not saved), "" when there are none.
std::string gather_notes(const std::vector<SeedOutcome>& outcomes);
// The seeds and per-seed angles of an evaluation's outcomes (NaN where a seed failed); returns the
// failures as "seed S: why; ..." ("" when none failed).
std::string gather_outcomes(const std::vector<SeedOutcome>& outcomes, std::vector<std::uint64_t>& seeds,
                            std::vector<double>& values);

class AorEvaluator {
 public:
  explicit AorEvaluator(AorEvaluatorSettings s);
  // Runs every seed of `spec` (its seed field is replaced). Failed seeds are reported, not thrown.
  // `status` is called from the worker threads (serialised by a lock) about every 0.05 s simulated.
  std::vector<SeedOutcome> evaluate(const LiftingCylinderSpec& spec,
                                    const std::function<void(const RunStatus&)>& status = {}) const;
  const AorEvaluatorSettings& settings() const { return s_; }
  int concurrent_runs() const;

 private:
  World packing_for(const LiftingCylinderSpec& spec, bool& reused, std::string& notes,
                    const StageProgress& progress) const;
  AorEvaluatorSettings s_;
};

}  // namespace demcal::experiments
