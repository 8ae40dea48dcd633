// SPDX-License-Identifier: GPL-3.0-or-later
// One evaluation of a calibration, sweep or sensitivity study (a candidate parameter set measured
// with K random packings), where it is kept, and its serialised form.
//
// The type lives in the core because every layer passes it: calib/ makes and searches with it,
// io/ keeps it in the evaluation log, app/ prints it. It holds no experiment type: the measured
// quantities are named numbers per seed.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace demcal {

struct Evaluation {
  std::vector<double> x;
  std::vector<std::uint64_t> seeds;
  std::vector<double> values;  // the measured response per seed (e.g. AoR in degrees)
  double objective = 0.0;
  bool failed = false;
  std::string message;  // why it failed
  std::string notes;    // what went wrong beside a result that stands (a side file not written)
  double wall_seconds = 0.0;
  std::int64_t index = -1;  // position in a batch's point list (calib/batch); -1 outside a batch
  // Every named measurement of the experiment, one value per seed in the order of `seeds` (NaN
  // where a seed failed), beside the one `values` holds: e.g. all three angle-of-repose
  // estimators, so that what the choice of estimator costs can be read from the same runs.
  std::map<std::string, std::vector<double>> measurements;
};

// The particle-steps an evaluation's runs took (every seed of every experiment: the measurements
// named "particle_steps" or "<experiment>.particle_steps"; a packing's preparation is not in
// them), 0 where none was logged. Over wall_seconds, the evaluation's speed.
double particle_steps(const Evaluation& e);

// Where evaluations are kept (an HDF5 file in io/evaluation_log; in memory in tests).
class EvaluationStore {
 public:
  virtual ~EvaluationStore() = default;
  virtual const std::vector<Evaluation>& evaluations() const = 0;
  virtual void append(const Evaluation& e) = 0;  // durable when it returns
};

class MemoryStore : public EvaluationStore {
 public:
  const std::vector<Evaluation>& evaluations() const override { return e_; }
  void append(const Evaluation& e) override { e_.push_back(e); }

 private:
  std::vector<Evaluation> e_;
};

// Serialised form (MPI messages, the evaluation log's journal): little-endian native layout,
// length-prefixed vectors and strings. unpack throws std::runtime_error for a truncated message.
std::string pack_evaluation(const Evaluation& e);
Evaluation unpack_evaluation(const std::string& bytes);

}  // namespace demcal
