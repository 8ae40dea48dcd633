// SPDX-License-Identifier: GPL-3.0-or-later
// The study runner: every method a study file (or a scene, a PIV config, a run's folder) can be
// run with. The command line (src/app/main.cpp) and Python (demcal.run_study) call these; each
// computes, writes its files and hands its lines to the report sink (engine/report.hpp), and
// returns the process exit status (0; 2 bad input and 3 a failed run are thrown as InputError /
// SimulationError / OutputError).
#pragma once
#include <string>
#include <vector>

namespace demcal::engine {

struct JointStudy;

// The method a study file is for: "scaling" ([scaling]), "run" (a sinkhole case: [sinkhole]),
// "sweep" / "sensitivity" (a [sweep] / [sensitivity] table without a calibration), else
// "calibrate". InputError naming the file if it cannot be read or parsed.
std::string study_method(const std::string& config_path);

// InputError naming `method` unless it is one of auto, calibrate, sweep, sensitivity, scaling, run.
void check_study_method(const std::string& method);

struct StudyRequest {
  std::string method = "auto";  // auto: study_method of the file
  std::string config;           // the study file
  std::string out_dir;          // empty: [output].directory of the file
  bool resume = false;
  bool quiet = false;
};
// Runs the study file with its method (InputError naming the method if it is not one of auto,
// calibrate, sweep, sensitivity, scaling, run); returns the method actually run beside the status.
struct StudyRun {
  std::string method;
  int status = 0;
};
StudyRun run_study(const StudyRequest& r);

struct RunOptions {
  std::string config;   // empty: the embedded default job
  std::string out_dir;  // empty: [output].directory of the config
  bool resume = false;
  bool force = false;  // replace an earlier run in the output directory
  int threads = 0;
  bool quiet = false;
  bool packing_only = false;  // sinkhole cases: stop after the packing
  bool large = false;         // scenes: run work above io::kMaxParticleSteps (refused without it)
};
int run_file(const RunOptions& o);

struct ExportOptions {
  std::string state;         // a World file (checkpoint or packing.h5)
  std::string liggghts_dir;  // write a LIGGGHTS deck, data file and STLs here
  bool open_holes = false;
  double skin = 0.0;  // 0: the state's own neighbour skin
  long long steps = 20000;
  long long chunk = 1000;
  int replicate = 1;
  std::string lift_wall;      // move this wall along its axis (or normal) from the state's time on
  double lift_speed = 0.008;  // m/s
};
int run_export(const ExportOptions& o);

struct AorOptions {
  std::string checkpoint;
  std::vector<double> axis = {0.0, 0.0, 0.0};  // a point on the pile axis; z = floor height
  int sectors = 8;
  double band_lo = 0.2, band_hi = 0.8;
  std::string photo;  // non-empty: write a synthetic side photograph there
  double photo_tilt = 0.0;
};
int run_aor(const AorOptions& o);

// `demcal inputs [--markdown]`: every experiment's inputs (docs/inputs.md is the Markdown form).
std::string inputs_text(bool markdown);
int print_inputs(bool markdown);

struct StudyOptions {
  std::string config;
  std::string out_dir;  // empty: [output].directory of the config
  bool resume = false;
  bool quiet = false;
  bool redraw = false;  // sweep, sensitivity: tables and pictures again from the run's CSV, nothing run
};
int run_calibrate(const StudyOptions& o);
// A study with [[objective]] tables (engine/joint_study.hpp), given its text.
int run_joint_text(const StudyOptions& o, const std::string& text);
// A study of the engine, however it was read (its file, or an older form translated to it).
int run_joint_study(const engine::JointStudy& s, const StudyOptions& o);
int run_sweep(const StudyOptions& o);
int run_sensitivity(const StudyOptions& o);

struct ScalingOptions {
  std::string config;
  std::string out_dir;  // empty: [output].directory of the config
  bool quiet = false;
  int threads = 0;  // > 0 overrides the case's threads
  // The TOML text of an [evaluation] table that replaces the config's own (the campaign's); empty: none.
  std::string evaluation_toml;
};
int run_scaling(const ScalingOptions& o);

struct PivOptions {
  std::string config;
  std::string out_dir;
};
int run_piv(const PivOptions& o);

struct SinkholeReportOptions {
  std::vector<std::string> dirs;  // output directories of `demcal run <case>`
  std::string out_dir = "out/sinkhole/report";
};
int run_case_report(const SinkholeReportOptions& o);

}  // namespace demcal::engine
