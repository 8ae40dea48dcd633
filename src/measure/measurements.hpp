// SPDX-License-Identifier: GPL-3.0-or-later
// What one run of a virtual lab test measured, in memory: named scalars (SI units, or degrees
// where the name says `_deg`), displacement-grid frames at asked times, and the final state. The
// experiments fill it (experiments/experiment.hpp), the objectives read it by name
// (objectives/objective.hpp), the app layer writes files from it.
#pragma once
#include <any>
#include <map>
#include <string>
#include <vector>

#include "measure/displacement_grid.hpp"
#include "sim/world.hpp"

namespace demcal::measure {

struct GridFrame {
  double t = 0.0;         // s (after the gate opened, for the sinkhole test)
  DisplacementGrid grid;  // on the asked grid's nodes
};

// Displacement frames an objective asks a run to gather (e.g. on the grid of a measured PIV field).
struct FrameRequest {
  std::vector<double> times;            // s after the test's origin (the gate opening)
  std::vector<DisplacementGrid> grids;  // the nodes to gather on, one per time
  double window = 0.0;                  // m, gathering window (0: the experiment's own)
};

struct Measurements {
  std::map<std::string, double> scalars;  // e.g. aor_silhouette_deg, void_ratio, critical_time_s
  std::vector<GridFrame> frames;          // the asked displacement frames, in the asked order
  World final_state;
  double particle_steps = 0.0, stepping_seconds = 0.0;
  // The run finished but its result is not one (e.g. the pile still moving at max_rest_time): the
  // evaluation counts the seed as failed with this message.
  std::string invalid;
  // The experiment's full result (e.g. experiments::LiftingCylinderResult), for the pictures of the
  // app layer; objectives never read it.
  std::any detail;

  // InputError naming the measurement and the known ones when it was not measured.
  double scalar(const std::string& name) const;
};

}  // namespace demcal::measure
