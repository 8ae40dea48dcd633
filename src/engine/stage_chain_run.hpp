// SPDX-License-Identifier: GPL-3.0-or-later
// The staged calibration's chain (issue 28 item 2), as `demcal calibrate` runs it: a one-parameter
// stage after others carries their answers' intervals into its own (the later test run at both
// ends of each earlier interval, calib/stage_chain.hpp), and two one-parameter stages of two
// parameters are also fitted jointly, with their 2-D confidence region (joint_region.png).
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "calib/optimiser.hpp"
#include "calib/root_fit.hpp"
#include "calib/stage_chain.hpp"
#include "engine/study_config.hpp"
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"

namespace demcal::engine {

// A one-parameter stage's answer, as the later stages and the joint fit see it.
struct StageAnswer {
  std::string stage, parameter;
  double target = 0.0;
  double value = 0.0, lo = 0.0, hi = 0.0;  // the answer and its total interval (own, or with the carried parts)
  bool identified = false;
  calib::RootFit fit;                           // the stage's own root fit
  std::vector<calib::Evaluation> evaluations;   // the stage's successful evaluations (search and final)
  std::map<std::string, double> set;            // what the stage held (e.g. rolling_friction = 0)
  double x_ref = 0.0;                           // the final point: the evaluated value nearest the answer
  std::vector<calib::Evaluation> carried_runs;  // the runs at the ends of the earlier intervals (x = {p, x_ref})
  std::vector<std::string> carried;             // the earlier parameters they moved
  std::map<std::string, calib::RootFit> fits;   // the root fit of every estimator (the study's included)
};

// One run of the test at `spec` with exactly these seeds, its first seed's pile kept as
// <out>/piles/<tag>.h5 (failures come back as failed evaluations, with their wall time).
using SeedsRun = std::function<calib::Evaluation(const experiments::LiftingCylinderSpec&,
                                                 const std::vector<std::uint64_t>&, const std::string& tag)>;

// The later stage `now` (its own answer set) carries every earlier answer whose parameter it neither
// fits nor holds: runs (or reads back from <out>/<stage>_carry.log.h5) its test at both ends of each
// earlier interval, then sets now.lo / now.hi to the total interval and writes its keys to
// `result`. Returns false (nothing carried; now keeps its own interval) where there is nothing to
// carry, and says why where a run failed.
bool carry_earlier_stages(const StudyConfig& c, const std::vector<StageAnswer>& earlier, const StudyStage& stage,
                          StageAnswer& now, const experiments::LiftingCylinderSpec& spec, const std::string& out,
                          bool resume, const SeedsRun& run, std::ostringstream& result);

// The joint fit of two stages' angles (the second carried the first's parameter): the joint answer,
// each parameter's joint interval, the region (printed, in result's [joint], joint_region.png).
void joint_fit(const StudyConfig& c, const StageAnswer& first, const StageAnswer& second, const std::string& out,
               std::ostringstream& result);

}  // namespace demcal::engine
