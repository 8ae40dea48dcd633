#include "experiments/lifting_cylinder/aor_evaluator.hpp"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <thread>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/checkpoint.hpp"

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

namespace {

// FNV-1a: a stable file-name hash of the packing key (the full key is compared on load).
std::string short_hash(const std::string& text) {
  const std::uint64_t h = fnv1a(text.data(), text.size());
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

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

AorEvaluator::AorEvaluator(AorEvaluatorSettings s) : s_(std::move(s)) {
  if (s_.seeds.empty()) throw InputError("evaluation: seeds must list at least one seed");
  if (s_.threads_per_run < 1) throw InputError("evaluation: threads_per_run must be >= 1");
  if (s_.parallel_runs < 0) throw InputError("evaluation: parallel_runs must be >= 0 (0 = cores / threads_per_run)");
}

int AorEvaluator::concurrent_runs() const {
  const int cores = omp_get_num_procs();
  const int p = s_.parallel_runs > 0 ? s_.parallel_runs : std::max(1, cores / s_.threads_per_run);
  return std::min<int>(p, static_cast<int>(s_.seeds.size()));
}

World AorEvaluator::packing_for(const LiftingCylinderSpec& spec, bool& reused, std::string& notes,
                                const StageProgress& progress) const {
  reused = false;
  if (s_.packing_dir.empty()) return prepare_packing(spec, progress);
  const std::string key = packing_key(spec);
  const std::string path = s_.packing_dir + "/packing_seed" + std::to_string(spec.seed) + "_" + short_hash(key) + ".h5";
  if (std::filesystem::exists(path)) {
    try {
      io::CheckpointMeta meta;
      meta.extra["packing_key"] = "";  // read_checkpoint fills the markers asked for
      World w = io::read_checkpoint(path, &meta);
      if (meta.extra["packing_key"] == key) {
        reused = true;
        return w;
      }
      std::fprintf(stderr, "note: %s was made with other inputs; making the packing again\n", path.c_str());
    } catch (const InputError& e) {  // damaged or cut short: made again (and rewritten) below
      notes += std::string(notes.empty() ? "" : "; ") + "packing unreadable, made again: " + e.what();
    }
  }
  World w = prepare_packing(spec, progress);
  const std::string note = side_file("packing " + path, [&] {
    std::filesystem::create_directories(s_.packing_dir);
    io::CheckpointMeta meta;
    meta.extra["packing_key"] = key;
    io::write_checkpoint(path, w, meta);
  });
  if (!note.empty()) notes += (notes.empty() ? "" : "; ") + note;
  return w;
}

std::vector<SeedOutcome> AorEvaluator::evaluate(const LiftingCylinderSpec& spec,
                                                const std::function<void(const RunStatus&)>& status) const {
  std::vector<SeedOutcome> out(s_.seeds.size());
  std::atomic<std::size_t> next{0};
  std::mutex lock;
  auto worker = [&] {
    for (std::size_t k; (k = next++) < s_.seeds.size();) {
      SeedOutcome& o = out[k];
      o.seed = s_.seeds[k];
      LiftingCylinderSpec sp = spec;
      sp.seed = o.seed;
      sp.threads = s_.threads_per_run;
      StageProgress progress;
      if (status)
        progress = [&, seed = o.seed](const std::string& stage, const World& w) {
          std::lock_guard<std::mutex> g(lock);
          status({seed, stage, w.time});
        };
      const auto t0 = std::chrono::steady_clock::now();
      try {
        World packing = packing_for(sp, o.packing_reused, o.notes, progress);
        o.result = run_from_packing(sp, std::move(packing), progress);
        o.aor_deg = pick(o.result.aor, s_.estimator);
        if (!o.result.came_to_rest) {
          o.failed = true;
          o.message = "the pile was still moving at max_rest_time (raise it, or rest_speed)";
        }
      } catch (const SimulationError& e) {
        o.failed = true;
        o.message = e.what();
      } catch (const InputError& e) {  // e.g. no flank to fit: a degenerate pile for these parameters
        o.failed = true;
        o.message = e.what();
      }
      o.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };
  const int n = concurrent_runs();
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return out;
}

}  // namespace demcal::experiments
