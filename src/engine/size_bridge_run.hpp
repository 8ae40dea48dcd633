// SPDX-License-Identifier: GPL-3.0-or-later
// The size bridge ([size_bridge], issue 15 item 5, issue 28 item 1) as `demcal calibrate` runs it
// after its last one-parameter stage: the fitted value at the fit's own cylinder and at each larger
// diameter (fill height in the fit's ratio), the bridge's seeds each, logged in size_bridge.log.h5
// (a resumed bridge reads back what it ran, in order). With target_half_width > 0, more seeds then
// run, a batch of the bridge's seed count at a time, at the size where they narrow the
// simulations' part of the bridged value's interval most per particle-step (calib::planned_sim_half
// over the logged particle-steps per seed; a size not run yet costs the largest run one's times
// (D / D_run)^4), until that part is within target_half_width or the runs have taken
// max_particle_steps (a count: the choices are reproducible from the config). The line and the
// bridged value (calib/size_bridge.hpp) for every estimator; then, with verify_at_lab_size, the
// lab's cylinder at the bridged value (lab_size.log.h5), its angle against the target.
#pragma once
#include <map>
#include <sstream>
#include <string>

#include "calib/optimiser.hpp"
#include "calib/root_fit.hpp"
#include "engine/stage_chain_run.hpp"
#include "engine/study_config.hpp"
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"

namespace demcal::engine {

struct BridgeRequest {
  const StudyConfig* c = nullptr;
  std::string out;
  bool resume = false;
  experiments::LiftingCylinderSpec spec;  // the last stage's test, its answer set
  calib::Parameter parameter;
  double value = 0.0;                          // the fitted value at the fit's size
  std::map<std::string, calib::RootFit> fits;  // the root fit at the fit's size, per estimator
  double target = 0.0;
};

void size_bridge(const BridgeRequest& q, const SeedsRun& run, std::ostringstream& result);

}  // namespace demcal::engine
