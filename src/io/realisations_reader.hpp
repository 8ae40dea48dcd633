// SPDX-License-Identifier: GPL-3.0-or-later
// The one reader of a study point's realisations (calib/ensemble.hpp), from the table that holds
// them ([evaluation] of a study or of a sinkhole case). Exactly one of:
//   seeds = [1, 2, 3]         these packings (distinct seeds, at least one)
//   realisations = N          N packings, seeds first_seed, first_seed + 1, ...
//   precision = { measurement = "critical_time_s", relative_ci95 = 0.10, min_realisations = 5,
//                 max_realisations = 12 }
//                             seeds first_seed, first_seed + 1, ... until the 95 % interval of the
//                             measurement is within +- relative_ci95 of its mean (defaults 0.10, 3,
//                             12); the measurement must be one of `measurements`
// None of them: `defaults`. Every value is range-checked here, once.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "calib/ensemble.hpp"
#include "io/toml_reader.hpp"

namespace demcal::io {

calib::Realisations read_realisations(Reader& r, const calib::Realisations& defaults, std::uint64_t first_seed,
                                      const std::vector<std::string>& measurements);

}  // namespace demcal::io
