// SPDX-License-Identifier: GPL-3.0-or-later
// The `demcal` subcommands. Each returns the process exit status.
#pragma once
#include <string>
#include <vector>

namespace demcal::engine {
struct JointStudy;
}

namespace demcal::app {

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
int run_command(const RunOptions& o);

struct BenchOptions {
  long long particles = 20000;
  long long steps = 2000;
  int threads = 0;
  bool three_d = false;
  std::string cache_dir = "out/bench-cache";
  double settle_time = 0.25;
  unsigned seed = 7;
  std::string from;             // time the steps of this checkpoint (a World, e.g. a sinkhole packing.h5)
  bool open_holes = false;      // open every wall's hole first (the trapdoor's gate: time its drainage)
  bool fresh_contacts = false;  // zero every contact history first (as a LIGGGHTS run of an export starts)
  int replicate = 1;            // copies along the periodic axis (the scene of `export --replicate N`)
};
int bench_command(const BenchOptions& o);

struct ExportOptions {
  std::string state;         // a World file (checkpoint or packing.h5)
  std::string liggghts_dir;  // write a LIGGGHTS deck, data file and STLs here
  bool open_holes = false;
  double skin = 0.0;  // 0: the state's own neighbour skin
  long long steps = 20000;
  long long chunk = 1000;
  int replicate = 1;
};
int export_command(const ExportOptions& o);

struct AorOptions {
  std::string checkpoint;
  std::vector<double> axis = {0.0, 0.0, 0.0};  // a point on the pile axis; z = floor height
  int sectors = 8;
  double band_lo = 0.2, band_hi = 0.8;
  std::string photo;  // non-empty: write a synthetic side photograph there
  double photo_tilt = 0.0;
};
int aor_command(const AorOptions& o);

// `demcal inputs [--markdown]`: every experiment's inputs (docs/inputs.md is the Markdown form).
std::string inputs_text(bool markdown);
int inputs_command(bool markdown);

struct StudyOptions {
  std::string config;
  std::string out_dir;  // empty: [output].directory of the config
  bool resume = false;
  bool quiet = false;
  bool redraw = false;  // sweep, sensitivity: tables and pictures again from the run's CSV, nothing run
};
int calibrate_command(const StudyOptions& o);
// A study with [[objective]] tables (engine/joint_study.hpp), given its text.
int joint_calibrate_command(const StudyOptions& o, const std::string& text);
// A study of the engine, however it was read (its file, or an older form translated to it).
int run_joint_study(const engine::JointStudy& s, const StudyOptions& o);
int sweep_command(const StudyOptions& o);
int sensitivity_command(const StudyOptions& o);

struct ScalingOptions {
  std::string config;
  std::string out_dir;  // empty: [output].directory of the config
  bool quiet = false;
  int threads = 0;  // > 0 overrides the case's threads
};
int scaling_command(const ScalingOptions& o);

struct PivOptions {
  std::string config;
  std::string out_dir;
};
int piv_command(const PivOptions& o);

struct SinkholeReportOptions {
  std::vector<std::string> dirs;  // output directories of `demcal run <case>`
  std::string out_dir = "out/sinkhole/report";
};
int sinkhole_report_command(const SinkholeReportOptions& o);

}  // namespace demcal::app
