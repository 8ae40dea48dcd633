// The calibration's evaluation log as an HDF5 file: one group per evaluation (parameters, seeds,
// per-seed values with their mean and standard error, objective, failure and its message, wall
// time) plus the parameter names, the config and the code version. Rewritten to `path.tmp` and renamed at every append, so a kill at
// any moment leaves the last complete log; `demcal calibrate --resume` reads it back.
#pragma once
#include <string>
#include <vector>

#include "calib/optimiser.hpp"

namespace demcal::io {

class Hdf5EvaluationLog : public calib::EvaluationStore {
 public:
  // resume = false: starts an empty log at `path` (InputError if one exists there).
  // resume = true: loads `path`; its parameter names and config must match (InputError otherwise).
  Hdf5EvaluationLog(std::string path, std::vector<std::string> parameter_names, std::string config_text, bool resume);

  const std::vector<calib::Evaluation>& evaluations() const override { return records_; }
  void append(const calib::Evaluation& e) override;
  const std::string& path() const { return path_; }

 private:
  void save() const;
  std::string path_;
  std::vector<std::string> names_;
  std::string config_;
  std::vector<calib::Evaluation> records_;
};

}  // namespace demcal::io
