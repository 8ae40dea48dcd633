// SPDX-License-Identifier: GPL-3.0-or-later
#include "experiments/experiment.hpp"

#include "core/error.hpp"
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"
#include "experiments/sinkhole_trapdoor/sinkhole.hpp"

namespace demcal::experiments {

void Experiment::request_frames(const FrameRequest& request) {
  if (!request.times.empty()) throw InputError("the " + name() + " test measures no displacement fields");
}

void Experiment::set_option(const std::string& option, const std::string&) {
  throw InputError("the " + name() + " test has no option '" + option + "'");
}

const std::vector<ExperimentInfo>& experiment_registry() {
  static const std::vector<ExperimentInfo> r = {
      {"lifting_cylinder", "angle of repose: a cylinder of sand lifted off a floor (paper section 3.1)",
       [] { return std::make_unique<LiftingCylinderExperiment>(); }},
      {"sinkhole", "quasi-2D trapdoor: a gate opens under a sand layer, which drains (paper sections 3.2, 4.1)",
       [] { return std::make_unique<SinkholeExperiment>(); }},
  };
  return r;
}

std::unique_ptr<Experiment> make_experiment(const std::string& name) {
  std::string known;
  for (const auto& e : experiment_registry()) {
    if (e.name == name) return e.make();
    known += (known.empty() ? "" : ", ") + e.name;
  }
  throw InputError("unknown experiment '" + name + "' (known: " + known + ")");
}

}  // namespace demcal::experiments
