// SPDX-License-Identifier: GPL-3.0-or-later
// A sinkhole case file (experiments/sinkhole_trapdoor/*.toml) and `demcal run <case>`:
//
//   [sinkhole]   any SinkholeSpec field by name (SI units), plus periodic_y, compaction, seed,
//                threads, strain_times = [T, ...]
//   [packing]    target_void_ratio, tolerance (0.01), column_width (m; 0 = fit on the full box),
//                algorithm ("secant" for one parameter, else "bobyqa"; any calib algorithm),
//                max_evaluations, xtol, initial_step, reuse_fit (true: in an ensemble, every
//                realisation after the first starts its fit at the first one's fitted values, so
//                that it costs one packing where that lands within the tolerance)
//   [[packing.parameter]] name (a SinkholeSpec field), lo, hi, initial, also = [field, ...]
//                (fields set to the same value, e.g. the rolling with the sliding friction)
//   [evaluation] the realisations (io/realisations_reader.hpp): seeds = [...], realisations = N
//                (seeds seed, seed + 1, ...) or precision = { measurement = "critical_time_s",
//                relative_ci95 = 0.10, min_realisations = 5, max_realisations = 12 }; each one an
//                independent packing (fitted to the target void ratio on its own) and drainage, run
//                in <directory>/seed_<seed>/, then summarised in <directory>/ensemble.*. None:
//                one realisation, the [sinkhole] seed, written in <directory> itself.
//   [output]     directory, checkpoint_interval (wall s between drainage checkpoints, 120)
//   [sensitivity] + [[sensitivity.parameter]]: `demcal sensitivity <case>` over [sinkhole] fields
//                (schema in engine/study_config.hpp; responses "critical_time", "void_ratio")
//
// The run: fit the preparation parameters to the target void ratio (every evaluation in
// packing_fit.log.h5, replayed by --resume). On the full box (column_width = 0, the default) each
// evaluation prepares the box itself and the best one so far is kept as packing.h5 with its
// packing_key: the box that is drained is the one whose void ratio was measured. On a column, the
// box is prepared afterwards with the fitted values (another realisation) and its void ratio is
// reported beside the column's. packing.h5 is re-used whenever its key matches -> open the gate
// and drain ->
// write series.csv, fields.h5, snapshots.h5/.xdmf, the PNG pictures and summary.toml.
#pragma once
#include <string>
#include <vector>

#include "calib/ensemble.hpp"
#include "calib/optimiser.hpp"
#include "engine/study_config.hpp"
#include <memory>
#include "experiments/sinkhole_trapdoor/sinkhole.hpp"

namespace demcal::engine {

using experiments::SinkholeSpec;

struct PackingFitParameter {
  calib::Parameter range;
  std::vector<std::string> also;
};

// [render]: camera frames of the front view (piv/render) at given times after the gate opened, as
// frames/frame_NNN.png, for demcal's PIV (the twin experiment of the PIV issue).
struct RenderSpec {
  std::vector<double> times;                      // s after the gate opened (empty: no frames)
  double px_per_m = 5000;                         // 0.2 mm per pixel
  double x0 = NAN, x1 = NAN, z0 = NAN, z1 = NAN;  // window (m); NaN: the box width, floor to D_t + d_max
};

// [calibrate]: `demcal calibrate <case>` fits named parameters of the drainage (e.g. the rolling
// friction) to measured displacement fields (objectives/piv_field) at given times after the gate
// opened. The packing is read from `packing` (a packing.h5 of `demcal run`), made once with the
// case's own friction; each candidate re-equilibrates it under its own friction before the gate
// opens (experiments::reequilibrate), as the lab's sand settles under its own. The fit is run by the
// calibration engine (engine::case_calibration_study: this table is an older form of its study).
struct CalibrateSpec {
  bool present = false;
  std::vector<std::string> measured;  // one field file per time (CSV / HDF5 / .mat, io/piv_import)
  std::vector<double> times;          // s after the gate opened
  std::string x = "x_m", y = "z_m", u = "u_m", v = "w_m", valid = "valid", units = "m";
  bool y_down = false;
  bool both_components = false;
  double window = 0.0;  // m, DEM gathering window (0: the case's subset)
  std::string packing;  // path of the packing to drain
  std::string algorithm = "bobyqa";
  int max_evaluations = 15;
  double xtol = 1e-3, initial_step = 0.0;
  std::vector<calib::Parameter> parameters;
};

struct SinkholeCase {
  std::string source, text, name;
  SinkholeSpec spec;
  double target_void_ratio = NAN;  // NaN: no fit, the spec's preparation values as given
  double tolerance = 0.01;
  double column_width = 0.0;
  std::string algorithm = "secant";  // [packing] default: secant for one parameter, else bobyqa
  int max_evaluations = 8;
  double xtol = 1e-3;
  double initial_step = 0.0;  // 0: 10 % of each range
  std::vector<PackingFitParameter> fit;
  // An ensemble's later realisations start their fit at the first realisation's fitted values: a
  // packing within the tolerance there is built once; one outside it is re-fitted from there.
  bool reuse_fit = true;
  std::string directory = "out/sinkhole";
  double checkpoint_interval = 120.0;  // wall seconds between drainage checkpoints (0: every observation)
  RenderSpec render;
  CalibrateSpec calibrate;
  engine::SensitivitySettings sensitivity;  // [sensitivity]: `demcal sensitivity <case>` (engine/study_config.hpp)
  calib::Realisations realisations;         // [evaluation]; default: the [sinkhole] seed alone
  // More than one realisation (or a precision rule): the case runs as an ensemble.
  bool is_ensemble() const { return realisations.precision || realisations.seeds.size() > 1; }
};

// The numbers of a realisation's summary.toml that a precision rule may name.
const std::vector<std::string>& sinkhole_summary_measurements();

// True when the TOML text has a [sinkhole] table (how `demcal run` tells a case from a scene).
bool is_sinkhole_case(const std::string& text);
// Parses and validates; InputError naming the file, table, key and value.
SinkholeCase load_sinkhole_case(const std::string& text, const std::string& source);

// Sets the named spec field (InputError for an unknown name).
void set_spec_field(SinkholeSpec& s, const std::string& name, double value);

}  // namespace demcal::engine
