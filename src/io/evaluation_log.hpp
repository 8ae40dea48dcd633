// SPDX-License-Identifier: GPL-3.0-or-later
// The calibration's evaluation log: an HDF5 file with one group per evaluation (parameters, seeds,
// per-seed values with their mean and standard error, every named measurement per seed, objective,
// failure and its message, notes, wall time) plus the parameter names, the config and the code version.
//
// While a study runs, each append goes to a journal beside it (`path.journal`): one record (the
// evaluation's sequence number, the evaluation packed as for the MPI farm, an FNV-1a hash of
// both), written with one checked write(2). An append therefore costs the same at the 5,000th
// evaluation as at the 1st, and a kill at any instant loses at most the record being written: a
// torn last record fails its length or hash check and is dropped on reading. The journal is merged
// into the HDF5 file (written anew in memory and renamed into place) when the log is closed and
// when it is opened again; a record whose number the HDF5 file already holds (a kill between the
// rename and the journal's removal) is skipped. A write the disk refuses throws OutputError naming
// the file and the system's reason; the file keeps every evaluation appended before.
#pragma once
#include <string>
#include <vector>

#include "core/evaluation.hpp"

namespace demcal::io {

// What a log holds, read without changing it (the HDF5 file and its journal's intact records):
// for `demcal` readers such as the Python module's read_evaluation_log.
struct EvaluationLogContents {
  std::vector<std::string> parameter_names;
  std::string config;
  std::vector<Evaluation> evaluations;
};
EvaluationLogContents read_evaluation_log(const std::string& path);  // InputError: not a log

class Hdf5EvaluationLog : public EvaluationStore {
 public:
  // resume = false: starts an empty log at `path` (InputError if one holding evaluations exists;
  // an empty one, left by a run stopped before its first evaluation, is replaced).
  // resume = true: loads `path` and its journal; parameter names and config must match.
  Hdf5EvaluationLog(std::string path, std::vector<std::string> parameter_names, std::string config_text, bool resume);
  ~Hdf5EvaluationLog() override;  // merges the journal (quietly: a failed merge keeps the journal)
  Hdf5EvaluationLog(const Hdf5EvaluationLog&) = delete;
  Hdf5EvaluationLog& operator=(const Hdf5EvaluationLog&) = delete;

  const std::vector<Evaluation>& evaluations() const override { return records_; }
  void append(const Evaluation& e) override;
  void close();  // merges the journal into the HDF5 file; OutputError if the disk refuses
  const std::string& path() const { return path_; }
  std::string journal_path() const { return path_ + ".journal"; }

 private:
  void load();        // the HDF5 file, then the journal's intact records
  void save() const;  // every record into a new HDF5 file, renamed over path_
  void open_journal();
  std::string path_;
  std::vector<std::string> names_;
  std::string config_;
  std::vector<Evaluation> records_;
  int journal_ = -1;  // file descriptor, -1 when closed
};

}  // namespace demcal::io
