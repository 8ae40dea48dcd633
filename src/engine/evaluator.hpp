// SPDX-License-Identifier: GPL-3.0-or-later
// One multi-seed evaluator and one packing store for every experiment (experiments/experiment.hpp):
// the unit of work of calibrate, sweep, sensitivity and the joint calibration engine.
//
// Cores: the K seeds run as independent simulations, `parallel_runs` at a time, each with
// `threads_per_run` OpenMP threads (default 1 thread and as many runs as cores: independent runs
// scale better than threads on a small scene, and a result then depends only on the config, not on
// the machine's core count, since a run's bits depend on its thread count). Across MPI ranks, the
// points of a batch are spread by calib/batch; each point's seeds run here.
//
// Packings: with a store directory, each seed's packing is saved there (HDF5 checkpoint) with its
// packing_key() text, and re-used by a later evaluation only when that text is identical;
// otherwise it is made anew. A packing that cannot be read is made again and a packing that cannot
// be saved is noted: the result stands either way.
//
// Failures are carried, not thrown: a seed whose simulation fails (SimulationError), whose inputs
// give no measurable result (InputError, e.g. a pile without a flank to fit) or whose run is
// invalid (Measurements::invalid) comes back with failed = true and the message.
#pragma once
#include <cmath>
#include <cstdint>
#include <optional>
#include <functional>
#include <string>
#include <vector>

#include "core/evaluation.hpp"
#include "experiments/experiment.hpp"

namespace demcal::engine {

using experiments::Experiment;
using experiments::StageProgress;

// A kept packing: a checkpoint file with the packing_key() text it was made with (and the wall
// seconds its making took): the one format of every packing demcal keeps, the store's below and a
// sinkhole case's packing.h5.
struct KeyedPacking {
  World world;
  double made_seconds = NAN;  // NaN: not recorded
};
// The file's packing when it was made with `key`; nullopt when it was made with other inputs (or
// has no key). InputError where it cannot be read.
std::optional<KeyedPacking> read_keyed_packing(const std::string& path, const std::string& key);
// The key the file was made with ("" where it has none); InputError where it cannot be read.
std::string keyed_packing_key(const std::string& path);
// Writes `w` with its key, the config text it came from and the seconds it took (NaN: not
// recorded); OutputError where it cannot be written.
void write_keyed_packing(const std::string& path, const World& w, const std::string& key,
                         const std::string& config_text = "", double made_seconds = NAN);

// The one step of every packing demcal keeps (the store below, a sinkhole case's packing.h5):
// the packing at `path` when it was made with `key`; else (no file, other inputs, or a file that
// cannot be read: a run killed while writing it) make() makes it, timed, and it is written there
// with the key and `config_text`. A write that fails throws OutputError where `must_write`, else
// it is a note (the packing stands). `note` says what was found and done.
struct KeptPacking {
  KeyedPacking packing;
  bool reused = false;
  bool other_inputs = false;  // the file there was made with other inputs (made again)
  std::string note;
};
KeptPacking keep_packing(const std::string& path, const std::string& key, const std::function<World()>& make,
                         const std::string& config_text = "", bool must_write = false);

class PackingStore {
 public:
  // "": no re-use. A directory is made if need be and must take a file (InputError otherwise: a
  // read-only packing_dir kept nothing, and said so only in each run's notes).
  explicit PackingStore(std::string dir = "");
  // The packing of `e` (its seed included): read when the store holds one of the same key, else
  // prepared (and saved). `notes` gathers what went wrong beside a packing that stands.
  World packing_for(const Experiment& e, bool& reused, std::string& notes, const StageProgress& progress) const;
  const std::string& directory() const { return dir_; }

 private:
  std::string dir_;
};

struct SeedEvaluatorSettings {
  std::vector<std::uint64_t> seeds = {1, 2};
  int threads_per_run = 1;
  int parallel_runs = 0;    // 0 = cores / threads_per_run (at least 1)
  std::string packing_dir;  // empty: no packing re-use
  // Under mpirun: seed k of every evaluation runs on rank k % ranks, and every rank gets every
  // seed's scalar measurements back (calib::all_gather). For a search that every rank runs in
  // lockstep (demcal calibrate); the full result (pile, frames) stays on the rank that ran the seed,
  // so the first seed's is always on rank 0. Off (the default) in a batch farmed point by point.
  bool spread_over_ranks = false;
};

struct SeedRun {
  std::uint64_t seed = 0;
  bool failed = false;
  std::string message;  // why it failed
  std::string notes;    // a packing that could not be read (made again) or saved; the result stands
  bool packing_reused = false;
  measure::Measurements measurements;  // only scalars where the seed ran on another rank
  bool ran_here = true;                // false: measured on another MPI rank (spread_over_ranks)
  double wall_seconds = 0.0;
};

// Live state of one run, for progress lines: stage name and simulated time.
struct RunStatus {
  std::uint64_t seed;
  std::string stage;
  double time;
};

class SeedEvaluator {
 public:
  explicit SeedEvaluator(SeedEvaluatorSettings s);  // InputError for bad settings
  // Runs every seed of `experiment` (its seed and thread count are replaced). `status` is called
  // from the worker threads (serialised by a lock) about every 0.05 s simulated; `done` (under the
  // same lock) when a seed has ended. The calling thread's CancelToken (core/cancel.hpp) reaches
  // every seed's thread.
  std::vector<SeedRun> evaluate(const Experiment& experiment, const std::function<void(const RunStatus&)>& status = {},
                                const std::function<void(const SeedRun&)>& done = {}) const;
  const SeedEvaluatorSettings& settings() const { return s_; }
  int concurrent_runs() const;

 private:
  SeedEvaluatorSettings s_;
  PackingStore store_;
};

// The seeds' notes ("seed S: ...; ..."), "" when there are none.
std::string gather_notes(const std::vector<SeedRun>& runs);
// The failures as "seed S: why; ..." ("" when none failed).
std::string gather_failures(const std::vector<SeedRun>& runs);
// Per seed, the named scalar (NaN where a seed failed or did not measure it).
std::vector<double> per_seed(const std::vector<SeedRun>& runs, const std::string& measurement);
// The runs as one evaluation: its seeds, `values` = the named measurement per seed, every scalar
// measurement per seed (NaN where a seed failed), the notes; returns the failures (gather_failures).
std::string gather_evaluation(const std::vector<SeedRun>& runs, const std::string& measurement, Evaluation& e);

}  // namespace demcal::engine
