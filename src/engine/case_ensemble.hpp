// SPDX-License-Identifier: GPL-3.0-or-later
// A sinkhole case as an ensemble of realisations (the case's [evaluation], calib/ensemble.hpp):
// each realisation is the whole case (its own packing, fitted to the target void ratio, and its
// own drainage) on its own seed, run in <directory>/seed_<seed>/ like a single case (resumable:
// a finished realisation is read back, an interrupted one continues). With a precision rule the
// realisations run one after another until the rule's interval is reached or its cap.
//
// What the ensemble writes in <directory>:
//   ensemble.csv         one row per realisation: its seed and every number of its summary.toml,
//                        with, from its series.csv, the lost mass, the surface settlement and
//                        z / D_t at its own T_c (*_at_tc)
//   ensemble.toml        per measurement: n, mean, sd, standard error and the 95 % interval of the
//                        mean (Student t, n - 1 degrees of freedom); the precision rule and whether
//                        it was reached or capped
//   ensemble.md          the same as a table, with each realisation's value
//   ensemble_series.csv  z / D_t (whole thickness, front), strong contacts (%: the domain, the zone
//                        above the gate, its shoulders), lost mass and surface settlement against
//                        T = t / T_c (each realisation on its own T_c) on a common grid: mean, 95 %
//                        band of the mean, n per grid point
//   ensemble_z_over_Dt.png, ensemble_strong_contacts.png, ensemble_strong_contacts_gate_zone.png,
//                        ensemble_lost_mass.png: the mean and band, each realisation drawn thin
//                        beside them
// The measurements also include engine/case_measures.hpp's series numbers (rise_T, ...).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/case_run.hpp"
#include "engine/case_outputs.hpp"
#include "calib/ensemble.hpp"

namespace demcal::engine {

// Runs the case's realisations and writes the ensemble's files; returns the exit status.
int run_sinkhole_ensemble(const SinkholeCase& c, const CaseRunOptions& o);

// The case as a later realisation runs it: with reuse_fit, each fitted parameter starts at the
// value the realisation in first_dir fitted (its summary.toml or packing_summary.toml); the case
// unchanged where that realisation has not finished its fit.
SinkholeCase with_reused_fit(const SinkholeCase& c, const std::string& first_dir);

// One realisation of an ensemble, in dir (its seed_folder under the ensemble's): read back if it
// finished earlier, resumed if it was interrupted, else run. SimulationError if it fails.
void run_case_realisation(const SinkholeCase& c, const CaseRunOptions& o, std::uint64_t seed, const std::string& dir);
std::string seed_folder(std::uint64_t seed);  // "seed_<seed>"

// What one ensemble directory holds: its realisations' outputs, in the order they ran.
struct EnsembleOutputs {
  std::string dir;
  std::vector<std::uint64_t> seeds;
  std::vector<SinkholeOutputs> runs;
  // The named number of every realisation (summary.toml, or a *_at_tc value; NaN where absent).
  std::vector<double> values(const std::string& measurement) const;
  calib::Estimate estimate(const std::string& measurement) const;
};
bool is_ensemble_dir(const std::string& dir);                   // holds an ensemble.csv
EnsembleOutputs load_ensemble_outputs(const std::string& dir);  // InputError naming what is missing
// An ensemble directory, or a single run's as an ensemble of one.
EnsembleOutputs load_case_outputs(const std::string& dir);

// A series column of each realisation against T = t / T_c on `grid` (realisations without T_c
// left out), with its mean and band.
calib::Band series_band(const std::vector<SinkholeOutputs>& runs, const std::string& column,
                        const std::vector<double>& grid, double scale = 1.0);

}  // namespace demcal::engine
