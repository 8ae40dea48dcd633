// The virtual lifting-cylinder angle-of-repose test (paper section 3.1), read like the lab
// protocol: a hollow cylinder (inner diameter D) standing on a floor plate is filled with the sand's
// size distribution (0.6-1.0 mm scaled by S), settled, lifted at a constant speed until its rim is
// clear of the pile, then removed; the pile runs until it is at rest (rms particle speed below a
// threshold, a kinetic-energy criterion) and its angle of repose is measured by the three
// estimators of src/measure/angle_of_repose.hpp.
//
// Stages: fill -> settle (struck off at the fill height, settled again) -> lift -> rest. The cylinder and floor are of the grains' elastic
// constants (as in the LIGGGHTS anchor deck) with their own friction and rolling friction.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "measure/angle_of_repose.hpp"
#include "sim/world.hpp"

namespace demcal::experiments {

struct LiftingCylinderSpec {
  // Geometry and protocol.
  double diameter = 0.030;          // m, inner diameter D (paper: 0.100)
  double fill_height = 0.030;       // m, height of the settled fill (paper: 0.100)
  double scale = 3.0;               // particle scaling factor S
  double d_min = 0.6e-3, d_max = 1.0e-3;  // m, the sand before scaling
  double lift_speed = 0.008;        // m/s
  double fill_solid_fraction = 0.75; // inserted solid = this x pi R^2 H, more than a settled fill
                                     // holds; what settles above H is struck off
  double settle_rest_speed = 1e-3;  // m/s rms: end of settling
  double rest_speed = 1e-3;         // m/s rms: the pile is at rest
  double max_settle_time = 0.5, max_rest_time = 1.5;  // s
  // Material (Table 2) and the parameters a calibration varies.
  double youngs_modulus = 3e8, poisson_ratio = 0.3, density = 2650, restitution = 0.2;
  double friction = 0.4, rolling_friction = 0.3;            // particle-particle
  double wall_friction = 0.4, wall_rolling_friction = 0.3;  // particle-cylinder and particle-floor
  std::uint64_t seed = 1;
  int threads = 0;
};

struct LiftingCylinderResult {
  measure::AngleOfRepose aor;
  std::size_t particles = 0;
  double settled_fill_height = 0.0;  // m, highest particle top after settling
  double simulated_time = 0.0;       // s
  double particle_steps = 0.0;
  double stepping_seconds = 0.0;
  bool came_to_rest = false;
};

// Progress: called with the stage name and the world about once per simulated 0.05 s.
using StageProgress = std::function<void(const std::string& stage, const World&)>;

// Throws InputError for a bad spec, SimulationError if the run fails.
LiftingCylinderResult run_lifting_cylinder(const LiftingCylinderSpec& spec, const StageProgress& progress = {});

}  // namespace demcal::experiments
