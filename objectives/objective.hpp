// SPDX-License-Identifier: GPL-3.0-or-later
// An objective of the calibration engine (objectives/engine.hpp): one term of a study's misfit,
// built from the registry (objectives/registry.hpp) by name from (experiment, measurement, target,
// weight), and evaluated on the K seeds' measurements (measure/measurements.hpp) of one candidate.
// A study sums several weighted terms, from one experiment or from several.
//
// Kinds (the formulas; K = the seeds that succeeded):
//   measurement       ((mean_k m_k - target) / scale)^2                      any named scalar
//   angle_of_repose   the same with measurement = aor_<estimator>_deg (default silhouette) and
//                     scale = 1 deg: (mean AoR - target)^2 in deg^2 (the registry's angle_of_repose row)
//   piv_field         the misfit of objectives/piv_field between the lab's fields and the
//                     ensemble-mean DEM field: at each node the mean over the seeds valid there,
//                     w_ens = (1 / K_n) sum_k w_k (and u likewise); a node valid in no seed is
//                     invalid. Each seed's own misfit is reported beside it (its spread is the
//                     realisation noise of the comparison).
// Each kind also gives the noise (standard error) of its misfit, for the one-parameter fit of the
// engine (calib/minimum_fit).
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "measure/measurements.hpp"

namespace demcal::objectives {

struct TermValue {
  double misfit = 0.0;           // dimensionless (measurement: in units of scale^2)
  std::vector<double> per_seed;  // the measurement per seed (piv_field: each seed's own misfit)
  double mean = 0.0;             // mean of per_seed
  // Each seed's own misfit, as if that seed alone were the candidate (measurement: ((m_k - target) /
  // scale)^2; piv_field: per_seed): the lab-realisation spread of the answer is read from these
  // (calib/minimum_fit.hpp, realisation_spread).
  std::vector<double> per_seed_misfit;
  // Where the misfit comes from (piv_field: "frame<k>.<zone>", the error of frame k in that zone,
  // objectives/piv_field): the ensemble's value and each seed's own.
  std::map<std::string, double> parts;
  std::map<std::string, std::vector<double>> parts_per_seed;
};

class Objective {
 public:
  virtual ~Objective() = default;
  virtual std::string describe() const = 0;  // formula with its target, for logs and result files
  virtual std::string measurement() const = 0;
  // Frames the experiment must gather for this term (none for scalar measurements).
  virtual measure::FrameRequest frames() const { return {}; }
  // InputError when no seed is given or a measurement is missing.
  virtual TermValue operator()(const std::vector<const measure::Measurements*>& seeds) const = 0;
  // The noise (standard error) of the term's misfit: here the standard error of the per-seed
  // values, sd / sqrt(K), where those are misfits themselves.
  virtual double misfit_noise(const TermValue& v) const;
};

class MeasurementObjective : public Objective {
 public:
  MeasurementObjective(std::string measurement, double target, double scale);
  std::string describe() const override;
  std::string measurement() const override { return measurement_; }
  TermValue operator()(const std::vector<const measure::Measurements*>& seeds) const override;
  // From the standard error e of the seed mean m: |d misfit / d m| e + (e / scale)^2, i.e.
  // (2 |m - target| e + e^2) / scale^2.
  double misfit_noise(const TermValue& v) const override;

 private:
  std::string measurement_;
  double target_, scale_;
};

struct PivEnsembleSettings {
  std::vector<measure::DisplacementGrid> measured;  // one per time
  std::vector<double> times;                        // s after the gate opened
  bool both_components = false;
  double window = 0.0;                                          // m, DEM gathering window (0: the experiment's subset)
  std::vector<double> frame_weights, zone_edges, zone_weights;  // objectives/piv_field.hpp
  bool zncc_weights = false;                                    // objectives/piv_field.hpp
};

class PivEnsembleObjective : public Objective {
 public:
  explicit PivEnsembleObjective(PivEnsembleSettings s);
  std::string describe() const override;
  std::string measurement() const override { return "piv_misfit"; }
  measure::FrameRequest frames() const override;
  TermValue operator()(const std::vector<const measure::Measurements*>& seeds) const override;

 private:
  PivEnsembleSettings s_;
};

// The node-wise mean of several fields on one grid (a node counts where it is valid).
measure::DisplacementGrid ensemble_mean(const std::vector<const measure::DisplacementGrid*>& fields);

}  // namespace demcal::objectives
