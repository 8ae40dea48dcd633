// SPDX-License-Identifier: GPL-3.0-or-later
// Running a sinkhole case (experiments/sinkhole_trapdoor/sinkhole_case.hpp) from the command line:
// `demcal run <case>` and `demcal calibrate <case>`, with every file they write. This is the app
// layer: experiments/ measure in memory, these functions write the measurements out.
#pragma once
#include <string>

#include "experiments/sinkhole_trapdoor/sinkhole_case.hpp"

namespace demcal::app {

using experiments::SinkholeCase;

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

// `demcal calibrate <case>`: the [calibrate] fit; writes calibrate.log.h5, evaluations.csv,
// result.toml and misfit.png in the output directory. Returns the exit status.
int calibrate_sinkhole_case(const SinkholeCase& c, const CaseRunOptions& o);

}  // namespace demcal::app
