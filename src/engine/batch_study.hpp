// SPDX-License-Identifier: GPL-3.0-or-later
// What `demcal sweep` and `demcal sensitivity` share: lifting-cylinder points evaluated in a batch
// (calib/batch: threads, and MPI ranks under mpirun) through one resumable HDF5 log on rank 0.
#pragma once
#include <string>
#include <vector>

#include "calib/batch.hpp"
#include "engine/study_config.hpp"

namespace demcal::engine {

std::string hms(double seconds);
std::string values_text(const std::vector<std::string>& names, const std::vector<double>& x);

// Evaluates one point: the [test] spec `base` with names[k] = x[k], each seed of [evaluation] in
// turn (the seeds of a point run one after another in its slot; the points run side by side).
// values = the estimator's angle per seed; a failed seed fails the point with its message. With
// piles_dir set, the first seed's pile is kept there as point<index+1>.h5. While a point runs, a
// line every `status_every_s` seconds of wall time (0: none) says its seed, stage and simulated
// time: a point of the lab's 100 mm cylinder runs for an hour and more.
calib::PointEvaluator aor_point_evaluator(const engine::StudyConfig& c, const experiments::LiftingCylinderSpec& base,
                                          const std::vector<std::string>& names, const std::string& out_dir,
                                          bool keep_piles, double status_every_s = 60.0);

struct LoggedBatch {
  std::vector<calib::Evaluation> by_index;  // rank 0: one per point (in point order); others: empty
  int new_count = 0;                        // evaluated in this run (not from the log)
  double seconds = 0.0;
  // The command's exit status: 0, or 3 (with a line saying so) when every point failed: the
  // outputs are then written but hold no result.
  int exit_status() const;
};

// Rank 0 opens the log (InputError if one exists without resume; a resumed log must match the
// config), runs every point the log lacks on all ranks and slots, appends each result the moment
// it arrives and prints a line per result (describe(e) says what was measured). Other ranks only
// evaluate.
LoggedBatch run_logged_batch(const std::vector<calib::BatchPoint>& points, const std::vector<std::string>& names,
                             const std::string& config_text, const calib::BatchSettings& batch,
                             const std::string& log_path, bool resume, const calib::PointEvaluator& evaluate,
                             const std::function<std::string(const calib::Evaluation&)>& describe);

// --redraw: the results of a finished run read back from the table it wrote (sweep.csv,
// points.csv), one Evaluation per point in point order, running nothing. Each point is found by its
// coordinates (columns `names`, to the 6 digits the table holds); the per-seed values are the
// columns `value_prefix` + seed, with "failed" and "wall_seconds". InputError naming the table when
// it is missing or a point has no row (a table of another config).
LoggedBatch batch_from_table(const std::vector<calib::BatchPoint>& points, const std::vector<std::string>& names,
                             const std::vector<std::uint64_t>& seeds, const std::string& table_path,
                             const std::string& value_prefix);

// A study's batch settings ([evaluation] parallel_runs and threads_per_run).
calib::BatchSettings batch_settings(const engine::StudyConfig& c);
// "N processes x S evaluations at a time x T threads" for the banner.
std::string batch_layout(const calib::BatchSettings& b);

}  // namespace demcal::engine
