// SPDX-License-Identifier: GPL-3.0-or-later
// Running a sinkhole case (engine/sinkhole_case.hpp) from the command line:
// `demcal run <case>`, with every file it writes (`demcal calibrate <case>` is an engine study:
// engine::case_calibration_study). This is the app
// layer: experiments/ measure in memory, these functions write the measurements out.
#pragma once
#include <string>

#include "engine/sinkhole_case.hpp"

namespace demcal::engine {

struct CaseRunOptions {
  std::string out_dir;  // overrides [output] directory
  bool resume = false;
  bool quiet = false;
  int threads = 0;                      // > 0 overrides [sinkhole] threads
  bool packing_only = false;            // stop after the packing (fit and box), with packing_summary.toml
  int interrupt_after_checkpoints = 0;  // tests: > 0 throws after that many drainage checkpoints
};

// Runs the case and writes its outputs; returns the process exit status.
int run_sinkhole_case(const SinkholeCase& c, const CaseRunOptions& o);

}  // namespace demcal::engine
