// SPDX-License-Identifier: GPL-3.0-or-later
// The one reader of a search's settings (calib::OptimiserSettings), for every table that holds
// them ([calibration] of a study, [packing] and [calibrate] of a sinkhole case):
//   algorithm        a calib algorithm (calib::check_algorithm), or one of `also` (e.g. "grid" of
//                    the engine); "" where the default depends on what is fitted (the caller's)
//   max_evaluations  1 to 100000
//   xtol             >= 0, in parameter units
//   initial_step     >= 0 (0: 10 % of each range)
//   failure_penalty  >= 0, and stop_on_failure: where `penalty` is true (a study's search)
// Each value is range-checked here, once; a key absent keeps the default given.
#pragma once
#include <string>
#include <vector>

#include "calib/optimiser.hpp"
#include "io/toml_reader.hpp"

namespace demcal::io {

struct OptimiserKeys {
  std::vector<std::string> also;  // algorithms besides calib's (checked by their own runner)
  bool penalty = true;            // failure_penalty and stop_on_failure are read
};

calib::OptimiserSettings read_optimiser(Reader& r, calib::OptimiserSettings defaults, const OptimiserKeys& keys = {});

}  // namespace demcal::io
