// SPDX-License-Identifier: GPL-3.0-or-later
// The numbers one sinkhole realisation gives for the paper's findings
// (experiments/paper/findings.toml), beside those of summary.toml's drainage. Two kinds:
//
// From the displacement field (whole thickness) in memory at the end of a drainage, written into
// summary.toml (case_run.cpp). "Settled" is -w >= the case's threshold (1.2 mm); the gate's centre
// is x = 0, its level z = 0 (measure/field_shape.hpp for the widths):
//   max_w_mm_at_tc, max_w_mm_at_T1_5      the largest settlement of the field at T = 1 and 1.5
//                                         (NaN where the drainage ended before 1.5 T_c)
//   settled_area_mm2_at_tc                the field's settled area at T_c
//   surface_width_mm_at_tc                the settled zone's span in the surface row
//   gate_level_width_mm_at_tc             ... in the row nearest z = B / 2
//   slip_width_ratio_at_tc                surface / gate-level width (1: vertical slip surfaces)
//   widening_slope_at_tc                  d(width)/dz of the settled zone over its rows
//   strain_zone_width_mm_at_half_depth    the span of |volumetric strain| >= 1 % in the row nearest
//                                         z = D_t / 2, at T_c
//   strain_zone_height_mm, strain_zone_width_mm, strain_zone_aspect   that zone's height, widest
//                                         span and height / width at T_c
//
// From series.csv, computed whenever a realisation is read back (so that earlier runs give them
// too), against T = t / T_c:
//   rise_T        the T between z/D_t (whole thickness) first reaching 0.1 and first reaching 0.9,
//                 each crossing interpolated linearly between observations
//   rise_R2       R^2 of a straight line through z/D_t against T over the observations within
//                 that window (NaN with fewer than 3)
//   strong_peak_T        the T of the strong-contact percentage's maximum over 0 < T <= 1
//   strong_peak_drop_pp  that maximum minus the percentage at T = 1 (percentage points)
//   strong_slope_pp      least-squares slope of the percentage against T over 0 <= T <= 1
//   arch_ratio_stage2    the strong share above the gate over that at its shoulders, at stage 2
//                        (the zones of SinkholeSample; NaN for a series without them)
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "engine/case_outputs.hpp"
#include "experiments/sinkhole_trapdoor/sinkhole.hpp"

namespace demcal::engine {

using Measures = std::vector<std::pair<std::string, double>>;

Measures field_measures(const experiments::SinkholeSpec& spec, const std::vector<experiments::GridFrame>& frames,
                        double Tc);

// The names series_measure answers, and the value of one of them for a realisation (NaN where its
// series cannot give it).
const std::vector<std::string>& series_measure_names();
double series_measure(const SinkholeOutputs& r, const std::string& name);

// The T at which the series y(T) first reaches level (linear between rows; NaN if never).
double first_crossing(const std::vector<double>& T, const std::vector<double>& y, double level);

}  // namespace demcal::engine
