// SPDX-License-Identifier: GPL-3.0-or-later
// The virtual quasi-2D sinkhole (trapdoor) test of the paper (sections 3.2 and 4.1), read like the
// lab protocol:
//
//   generate  -> spheres of the sand's size distribution (0.6-1.0 mm scaled by S) are inserted at
//                random in layers of `layer_height` (the lab placed the sand layer by layer) and
//                each layer settles under gravity with the *preparation* friction;
//   compact   -> optional: a rigid top plate is pressed down until it carries `compaction_pressure`
//                (a static surcharge, as tamping does), then lifted off (compaction = "plate"); or
//                the box is tapped `tap_count` times (compaction = "tap"): each tap one cycle of a
//                vertical shake of peak acceleration `tap_intensity` x g at `tap_frequency`, then
//                `tap_rest` s at rest (the lab's vibrated or knocked mould), after each layer from
//                `tap_from_layer` on (1: every layer; the last: the whole box once);
//   strike off-> grains whose centre lies above the soil height D_t are removed; settle again;
//   restore   -> the calibrated friction (Table 2) is assigned and the layer re-equilibrates;
//   open gate -> the gate (width B, centred in the floor) opens at t0; grains that fall through it
//                are removed and counted (lost mass);
//   drain     -> run until the sinkhole is open (the surface above the gate reaches the floor) plus
//                `after_open`, or T = t / T_c reaches `stop_after_tc`, or `max_drain_time`.
//
// Box: width W (300 mm), soil height D_t, slab thickness `thickness_factor` x the largest scaled
// diameter, front (y = 0, the camera side) and back (y = t) walls of their own material and friction
// (the acrylic faces) or periodic along y (`periodic_y`), side walls and floor of the box material.
//
// The preparation friction is the knob that sets the void ratio (fit_packing, section 4.1: "by
// varying friction coefficients during particle settling combined with compaction").
#pragma once
#include <memory>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/fields.hpp"
#include "experiments/experiment.hpp"
#include "measure/displacement_grid.hpp"
#include "measure/void_ratio.hpp"
#include "sim/world.hpp"

namespace demcal::experiments {

struct SinkholeSpec {
  // Geometry (m).
  double width = 0.300;                   // W
  double soil_height = 0.050;             // D_t (triggering depth = soil height above the gate)
  double gate_width = 0.050;              // B
  double thickness_factor = 2.5;          // slab thickness / largest scaled diameter
  bool periodic_y = false;                // periodic across the thickness instead of front/back walls
  double scale = 3.0;                     // particle scaling factor S
  double d_min = 0.6e-3, d_max = 1.0e-3;  // the sand before scaling, uniform by number
  // Grains (Table 2) and the calibrated friction of the test.
  double youngs_modulus = 3e8, poisson_ratio = 0.3, density = 2650, restitution = 0.2;
  double friction = 0.4, rolling_friction = 0.3;
  double face_friction = 0.4, face_rolling_friction = 0.3;  // grain-acrylic (front and back faces)
  double box_friction = 0.4, box_rolling_friction = 0.3;    // grain-side walls and floor
  // Preparation.
  double prep_friction = 0.4;           // grain-grain sliding friction while settling
  double prep_rolling_friction = 0.3;   // grain-grain rolling friction while settling
  double layer_height = 0.050;          // m, thickness of each placed layer
  double fill_solid_fraction = 0.70;    // solid inserted per layer / layer volume (> what settles)
  double insert_solid_fraction = 0.28;  // solid fraction of the random insertion region
  std::string compaction = "none";      // "none", "plate" or "tap"
  double compaction_pressure = 5e3;     // Pa on the top plate ("plate")
  double compaction_speed = 0.05;       // m/s, plate approach speed
  double tap_intensity = 2.0;           // Gamma: a tap's peak box acceleration / g ("tap")
  double tap_frequency = 30.0;          // Hz of the one-cycle shake of a tap
  double tap_count = 10;                // taps per layer (a whole number)
  double tap_rest = 0.03;               // s at rest after each tap
  double tap_from_layer = 1;            // layers from this one on are tapped (1: every layer; the
                                        // number of layers: the whole box once, at the end)
  double settle_rest_speed = 2e-3;      // m/s rms: a layer has settled
  double max_settle_time = 0.4;         // s per settling stage
  // Void-ratio measurement: the core region is clear of the side walls, the floor and the free
  // surface by `void_clearance` x the largest scaled diameter and spans the slab's thickness.
  double void_clearance = 2.0;
  double void_clearance_y = 0.0;  // the same from the front and back faces (0: the whole thickness)
  // Drainage and measurements.
  double max_drain_time = 1.5;                 // s after the gate opened
  double after_open = 0.05;                    // s run on after the channel opened
  double stop_after_tc = 0.0;                  // > 0: also stop at T = t / T_c = this (deep boxes drain for seconds)
  double threshold = 1.2e-3;                   // m, settlement that marks the critical stage and z
  double observe_interval = 1e-3;              // s between observations (grids, contacts, time series)
  double subset = 0.010;                       // m, PIV subset (gathering window) size
  double spacing = 0.005;                      // m, grid spacing
  double network_interval = 0.01;              // s between kept contact networks
  double front_gap = 0.25;                     // front layer: gap to the front face below this x d_min (scaled)
  std::vector<double> strain_times{0.5, 1.0};  // T = t / T_c at which strain fields are written
  std::uint64_t seed = 1;
  int threads = 0;

  double thickness() const { return thickness_factor * d_max * scale; }
  double dmax() const { return d_max * scale; }
  double dmin() const { return d_min * scale; }
};

// Throws InputError naming the first bad value.
void validate_spec(const SinkholeSpec& spec);

// The numeric inputs, each with its unit and physical range (the keys of a case's [sinkhole] table
// and the names a packing fit, a calibration or a sensitivity study may vary).
const FieldTable<SinkholeSpec>& sinkhole_fields();

// Every input the packing depends on, one "key = value" per line (stored with a saved packing;
// a packing made with other inputs is never re-used).
std::string packing_key(const SinkholeSpec& spec, double column_width = 0.0);

struct PackingReport {
  measure::VoidRatio core;      // the core region (see void_clearance)
  measure::VoidRatio whole;     // the whole layer up to its mean surface height
  double surface_height = 0.0;  // m, mean of the highest grain tops in columns of one d_max
  std::size_t particles = 0;
  double simulated_time = 0.0, particle_steps = 0.0, stepping_seconds = 0.0;
};

// generate + compact + strike off + restore. column_width > 0 makes a narrow column of that width,
// periodic along x, without side walls or gate (a cheap stand-in for the packing fit: the void
// ratio of the box's core does not depend on its width). The report is of the final state.
// "restore" sets the spec's friction (friction, rolling_friction, ...) and settles again; with
// reequilibrate = false the packing stops before it, at the preparation friction (a calibration's
// shared packing: each candidate re-equilibrates it under its own friction, reequilibrate()).
World prepare_packing(const SinkholeSpec& spec, PackingReport* report = nullptr, double column_width = 0.0,
                      const StageProgress& progress = {}, bool reequilibrate = true);

// The packing settled again under the spec's friction (the "restore" step of prepare_packing).
World reequilibrate(const SinkholeSpec& spec, World packing, const StageProgress& progress = {});

PackingReport measure_packing(const SinkholeSpec& spec, const World& w, bool column = false);

// --- drainage ---------------------------------------------------------------------------------

struct SinkholeSample {  // one observation
  double t = 0.0;        // s since the gate opened
  std::size_t particles = 0, lost = 0;
  double lost_mass = 0.0;         // kg
  double surface_settlement = 0;  // m, mean settlement of the surface grains above the gate
  double z_displaced = 0;         // m, highest grid node above the gate settled by >= threshold
  double z_front = 0;             // m, the same on the front-layer grid
  double surface_centre = 0;      // m, height of the highest grain top above the gate centre
  double strong_fraction = 0;     // of particle-particle contacts with F_n > 2 mean
  // the same share counted in zones (F_n > 2 x the domain's mean; NaN where a zone holds no
  // contact): above the gate (|x| < B, 0 < z < D_t) and its two shoulders (B < |x| < 3B, same height)
  double strong_gate_zone = NAN, strong_shoulders = NAN;
  double coordination = 0;    // 2 pair contacts / particles
  double mean_force = 0;      // N, of particle-particle contacts
  std::size_t contacts = 0;   // particle-particle contacts
  double kinetic_energy = 0;  // J
};

struct GridFrame {
  double t = 0.0;
  measure::DisplacementGrid front, whole;
};

struct NetworkFrame {  // particle-particle contacts projected on the x-z plane
  double t = 0.0;
  std::vector<float> x1, z1, x2, z2, force;  // centres of the two grains (m) and normal force (N)
};

struct StageTimes {  // s since the gate opened; NaN when not reached
  double stage2 = NAN, stage3 = NAN, stage4 = NAN;
};

struct SinkholeResult {
  std::vector<SinkholeSample> samples;
  std::vector<GridFrame> frames;  // one per observation
  double critical_time = NAN;     // T_c, s after the gate opened (NaN: not reached)
  StageTimes stages;
  std::size_t initial_particles = 0;
  double particle_steps = 0.0, stepping_seconds = 0.0;  // of the drainage
  World final_state;
  std::vector<NetworkFrame> networks;  // every network_interval
};

// What a resumed drainage needs besides the World and the results so far.
struct DrainState {
  double t0 = 0.0;              // simulated time the gate opened
  std::size_t lost0 = 0;        // removal records before the gate opened
  double surface_height = 0.0;  // m, mean surface at the gate opening (for the surface grains)
  double next_network = 0.0;    // s after the gate opened: when the next network is kept
};

struct DrainResume {
  World world;             // mid-drainage state (x_origin = positions at the gate opening)
  SinkholeResult partial;  // samples, frames and networks up to the checkpoint
  DrainState state;
};

struct DrainOptions {
  StageProgress progress;
  std::function<void(const SinkholeSample&)> on_sample;                 // after each observation
  std::function<void(const World&, const SinkholeSample&)> on_observe;  // the state at each observation
  // After each observation, when checkpoint_due() says so: save the state (see DrainResume).
  std::function<bool()> checkpoint_due;
  std::function<void(const World&, const SinkholeResult&, const DrainState&)> on_checkpoint;
  double snapshot_interval = 0.0;  // s; > 0 calls on_snapshot that often
  std::function<void(const World&)> on_snapshot;
};

// Opens the gate of a prepared box (not a column) and drains it with the observers; with `resume`,
// continues a drainage from its checkpoint instead (bit for bit: same binary and thread count).
SinkholeResult run_drainage(const SinkholeSpec& spec, World packing, const DrainOptions& options = {},
                            const DrainResume* resume = nullptr);

// Settlement and stage rules (pure functions of the data; tested on their own).
// The highest node (z of the node, m above the floor) with |x| <= half_width whose vertical
// displacement is <= -threshold, or 0 when none.
double displaced_height(const measure::DisplacementGrid& g, double half_width, double threshold);
StageTimes detect_stages(const std::vector<SinkholeSample>& s, const SinkholeSpec& spec);

// The protocol (experiments/experiment.hpp) over a SinkholeSpec: prepare = prepare_packing of the
// full box up to its re-equilibration, run = reequilibrate under the candidate's friction, then
// run_drainage. The packing (fill, settle, strike off at the preparation friction) does not depend
// on the candidate, so one packing per seed serves every candidate of a friction calibration; a
// candidate's friction (friction, rolling_friction and the face and box friction) acts from the
// re-equilibration on, as a lab sand's does (and as `demcal run` of a case makes its packing). A
// given packing (set_packing: a case's packing.h5, made at the case's friction) is re-equilibrated
// under the candidate's friction too. Before, the candidates' friction acted from the gate opening
// only, on packings re-equilibrated at the study's friction: a PIV twin of the paper's box with
// mu_r = 0.1 read 0.237 [0.190, 0.285] from candidates re-equilibrated at 0.3, and 0.1 from
// candidates re-equilibrated at 0.1 (results/coverage/README.md). Measurements:
//   void_ratio (of the core region, after the re-equilibration), critical_time_s (T_c, NaN: not reached),
//   stage2_time_s, stage3_time_s, stage4_time_s, lost_mass_kg, initial_particles
// and the asked frames (request_frames: the whole-thickness displacements gathered on the asked
// grids at the asked times after the gate opened; with frames asked, the drainage stops after the
// last one, so T_c may then be NaN). `detail` holds the SinkholeResult.
class SinkholeExperiment : public Experiment {
 public:
  explicit SinkholeExperiment(SinkholeSpec spec = {});
  std::string name() const override { return "sinkhole"; }
  std::unique_ptr<Experiment> clone() const override { return std::make_unique<SinkholeExperiment>(*this); }
  FieldSchema inputs() const override { return sinkhole_fields().schema(); }
  void set(const std::string& input, double value) override { sinkhole_fields().set(spec_, input, value); }
  double get(const std::string& input) const override { return sinkhole_fields().get(spec_, input); }
  void set_seed(std::uint64_t seed) override { spec_.seed = seed; }
  void set_threads(int threads) override { spec_.threads = threads; }
  std::uint64_t seed() const override { return spec_.seed; }
  std::vector<std::string> option_names() const override { return {"periodic_y", "compaction"}; }
  void set_option(const std::string& name, const std::string& value) override;
  void fix_packing_inputs() override;
  std::vector<std::string> measurement_names() const override;
  void request_frames(const FrameRequest& request) override;
  std::string packing_key() const override;
  World prepare(const StageProgress& progress) const override;
  measure::Measurements run(World packing, const StageProgress& progress) const override;
  const SinkholeSpec& spec() const { return spec_; }
  // Drain this packing instead of preparing one (a case's [calibrate] packing file, read by the
  // caller): prepare() returns a copy, and the packing key names `label` (its file).
  void set_packing(std::shared_ptr<const World> packing, const std::string& label);

 private:
  SinkholeSpec packing_spec() const;  // spec_ with the friction the packing is made with
  std::shared_ptr<const World> given_packing_;
  std::string given_label_;
  SinkholeSpec spec_;
  double packing_friction_[6];  // friction, rolling, face, face rolling, box, box rolling at construction
  FrameRequest frames_;
};

}  // namespace demcal::experiments
