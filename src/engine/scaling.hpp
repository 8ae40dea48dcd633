// SPDX-License-Identifier: GPL-3.0-or-later
// The cases of a particle-scaling study (`demcal scaling`, engine/runner.hpp): the sinkhole case
// at each factor S, as scaling_run.cpp runs it, with the folder it runs in (<out>/S<S>/). The
// campaign (engine/campaign.hpp) runs their realisations itself, then `run_scaling` reads them back.
#pragma once
#include <string>
#include <vector>

#include "engine/sinkhole_case.hpp"

namespace demcal::engine {

struct ScaledCase {
  SinkholeCase c;
  std::string dir;
  double factor = 0.0;
};

// evaluation_toml: as ScalingOptions::evaluation_toml. out_dir empty: the config's [output].directory.
std::vector<ScaledCase> scaling_cases(const std::string& config, const std::string& out_dir,
                                      const std::string& evaluation_toml = "");

}  // namespace demcal::engine
