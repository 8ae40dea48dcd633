// SPDX-License-Identifier: GPL-3.0-or-later
// The virtual lifting-cylinder angle-of-repose test (paper section 3.1), read like the lab
// protocol: a hollow cylinder (inner diameter D) standing on a floor plate is filled with the sand's
// size distribution (0.6-1.0 mm scaled by S), settled, lifted at a constant speed until its rim is
// clear of the pile, then removed; the pile runs until it is at rest (rms particle speed below a
// threshold, a kinetic-energy criterion) and its angle of repose is measured by the three
// estimators of src/measure/angle_of_repose.hpp.
//
// Stages: fill -> settle (struck off at the fill height, settled again) -> lift -> rest. The cylinder
// and floor are of the grains' elastic constants (as in the LIGGGHTS anchor deck); their friction
// and rolling friction are the grains' own unless wall_friction / wall_rolling_friction are given
// (then those, throughout).
//
// Packing re-use. fill + settle is split off (prepare_packing) from lift + rest (run_from_packing).
// The packing depends only on the inputs that packing_key() lists: geometry, size distribution and
// scale, elastic constants, restitution, the preparation friction, the settling criteria, the seed,
// the thread count and the code version. With prep_friction / prep_rolling_friction set, the fill is
// settled with those fixed values and the test's own friction is assigned before the lift (then the
// column re-equilibrates inside the cylinder), so one packing per seed serves every candidate of a
// friction calibration: valid because the candidate's friction is not an input of the packing, and
// the protocol states that the fill was prepared with the preparation friction. Without them
// (NaN, the default) the packing is settled with the test's friction and so is specific to it.
// The lift ends when the rim is clear of the pile: half a largest diameter above the highest grain
// within the cylinder's radius (or above the settled fill, whichever comes first).
#pragma once
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/fields.hpp"
#include "experiments/experiment.hpp"
#include "measure/angle_of_repose.hpp"
#include "sim/world.hpp"

namespace demcal::experiments {

struct LiftingCylinderSpec {
  // Geometry and protocol.
  double diameter = 0.030;                            // m, inner diameter D (paper: 0.100)
  double fill_height = 0.030;                         // m, height of the settled fill (paper: 0.100)
  double scale = 3.0;                                 // particle scaling factor S
  double d_min = 0.6e-3, d_max = 1.0e-3;              // m, the sand before scaling
  double lift_speed = 0.008;                          // m/s
  double fill_solid_fraction = 0.75;                  // inserted solid = this x pi R^2 H, more than a settled fill
                                                      // holds; what settles above H is struck off
  double settle_rest_speed = 1e-3;                    // m/s rms: end of settling
  double rest_speed = 1e-3;                           // m/s rms: the pile is at rest
  double max_settle_time = 0.5, max_rest_time = 1.5;  // s
  // Time step: this fraction of the smallest grain's Rayleigh time, in every stage (fill, settle,
  // lift, rest). 0.2 is the conservative default of the first round; the default calibration runs
  // at 0.3 (results/lifting_cylinder/time_step.md: the angle moves less than its seed noise).
  double rayleigh_fraction = 0.2;
  // Material (Table 2) and the parameters a calibration varies.
  double youngs_modulus = 3e8, poisson_ratio = 0.3, density = 2650, restitution = 0.2;
  double friction = 0.4, rolling_friction = 0.3;  // particle-particle
  // Particle-cylinder and particle-floor friction; NaN (the default) = walls of the grains' own
  // material: the preparation friction while the fill settles, the test's own friction from the
  // lift on (issue 15: most users expect walls of the same material unless they say otherwise).
  double wall_friction = std::numeric_limits<double>::quiet_NaN();
  double wall_rolling_friction = std::numeric_limits<double>::quiet_NaN();
  // Friction while the fill settles (particle-particle); NaN = the test's own (see above).
  double prep_friction = std::numeric_limits<double>::quiet_NaN();
  double prep_rolling_friction = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t seed = 1;
  int threads = 0;
  // The contact law (a name of contact/registry.cpp), for a user who calibrates the parameter the
  // law of their own code uses (e.g. hertz_mindlin_cdt for EDEM's type A rolling friction).
  std::string contact_model = "hertz_mindlin_epsd2";
};

// The spec's numeric inputs, each with its unit and physical range: the keys of a study config's
// [test] table and the names a calibration or sweep may vary (seed and threads excepted: they come
// from [evaluation]). A value outside its range is refused when the file is read.
const FieldTable<LiftingCylinderSpec>& lifting_cylinder_fields();

// The interval of the AoR samples during the rest (LiftingCylinderResult::rest_aor_deg); sample k
// is at k * this after the cylinder was removed, measured as "rest_aor_deg.<k>".
inline constexpr double kRestSampleInterval = 0.05;  // s

struct LiftingCylinderResult {
  measure::AngleOfRepose aor;
  std::size_t particles = 0;
  double settled_fill_height = 0.0;  // m, highest particle top after settling
  double simulated_time = 0.0;       // s
  double particle_steps = 0.0;       // of lift + rest (run_from_packing); the packing's cost is not in these
  double stepping_seconds = 0.0;
  bool came_to_rest = false;
  double lift_end_time = 0.0;  // s, when the rim cleared the pile and the cylinder was removed
  // The silhouette angle during the rest, every kRestSampleInterval after the cylinder was removed
  // (the first at its removal) until the pile came to rest: how the pile's angle settles.
  std::vector<double> rest_aor_deg;
  World final_state;  // the pile at rest (for snapshots and pictures)
};

// Progress (experiments/experiment.hpp StageProgress): called with the stage name and the world
// about once per simulated 0.05 s.

// The walls' protocol in words, for outputs: "walls of the grains' own friction ..." or the values.
std::string wall_protocol(const LiftingCylinderSpec& spec);

// Every input the packing depends on, one "key = value" per line (stored with a saved packing and
// compared on re-use: a packing made with other inputs is never re-used).
std::string packing_key(const LiftingCylinderSpec& spec);

// fill + settle: the filled, struck-off, settled cylinder (not yet lifted).
World prepare_packing(const LiftingCylinderSpec& spec, const StageProgress& progress = {});

// lift + rest from a packing made by prepare_packing with the same packing_key; assigns the spec's
// friction first. The whole test = run_from_packing(spec, prepare_packing(spec)).
LiftingCylinderResult run_from_packing(const LiftingCylinderSpec& spec, World packing,
                                       const StageProgress& progress = {});

// Throws InputError for a bad spec, SimulationError if the run fails.
LiftingCylinderResult run_lifting_cylinder(const LiftingCylinderSpec& spec, const StageProgress& progress = {});

// The protocol (experiments/experiment.hpp) over a LiftingCylinderSpec. Measurements:
//   aor_silhouette_deg, aor_profile_deg, aor_cone_deg        the three estimators (deg)
//   aor_silhouette_spread_deg, aor_profile_spread_deg         their spread over flanks / sectors
//   pile_height_m, settled_fill_height_m, lift_end_time_s, particles
// A pile still moving at max_rest_time is an invalid run. `detail` holds the LiftingCylinderResult.
class LiftingCylinderExperiment : public Experiment {
 public:
  explicit LiftingCylinderExperiment(LiftingCylinderSpec spec = {}) : spec_(std::move(spec)) {}
  std::string name() const override { return "lifting_cylinder"; }
  std::unique_ptr<Experiment> clone() const override { return std::make_unique<LiftingCylinderExperiment>(*this); }
  FieldSchema inputs() const override { return lifting_cylinder_fields().schema(); }
  void set(const std::string& input, double value) override { lifting_cylinder_fields().set(spec_, input, value); }
  double get(const std::string& input) const override { return lifting_cylinder_fields().get(spec_, input); }
  void set_seed(std::uint64_t seed) override { spec_.seed = seed; }
  void set_threads(int threads) override { spec_.threads = threads; }
  std::uint64_t seed() const override { return spec_.seed; }
  std::vector<std::string> option_names() const override { return {"contact_model"}; }
  void set_option(const std::string& name, const std::string& value) override;
  std::vector<std::string> measurement_names() const override;
  std::string packing_key() const override { return experiments::packing_key(spec_); }
  World prepare(const StageProgress& progress) const override { return prepare_packing(spec_, progress); }
  measure::Measurements run(World packing, const StageProgress& progress) const override;
  const LiftingCylinderSpec& spec() const { return spec_; }
  LiftingCylinderSpec& spec() { return spec_; }

 private:
  LiftingCylinderSpec spec_;
};

}  // namespace demcal::experiments
