// SPDX-License-Identifier: GPL-3.0-or-later
// TOML scene files -> a ready Simulation and a list of named stages (the lab protocol). Validated
// once here: an unknown key, a missing key or an out-of-range value is an InputError naming the
// file, the table, the key, the value and what was expected. Everything inside is SI.
//
// Schema (see experiments/default/trapdoor_small.toml for a complete example):
//   [simulation] seed, contact_model, dt, rayleigh_fraction, gravity, skin, threads,
//                max_overlap_fraction, sort_every
//   [domain]     lo, hi, periodic
//   [[material]] name, youngs_modulus, poisson_ratio, density
//   [[interaction]] materials = [a, b], restitution, friction, rolling_friction, tangential_damping
//   [[wall]]     name, type = plane | plate | cylinder | box, material, geometry keys per type,
//                velocity, move_start, move_stop, remove_at
//   [[sink]]     name, lo, hi
//   [[stage]]    name, action = insert | settle | run | open_hole | remove_wall | move_wall | delete_above
//   [output]     directory, snapshot_interval, contacts, checkpoint_interval
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "sim/insertion.hpp"
#include "sim/simulation.hpp"

namespace demcal::io {

enum class StageAction { Insert, Settle, Run, OpenHole, RemoveWall, MoveWall, DeleteAbove };

struct Stage {
  std::string name;
  StageAction action = StageAction::Run;
  InsertSpec insert;            // Insert
  double duration = 0.0;        // Run; MoveWall: how long the motion lasts (inf = until removed)
  double max_time = 1.0;        // Settle: give up after this much simulated time
  double rest_velocity = 2e-4;  // Settle: done when the rms particle speed is below this, m/s
  double min_time = 0.0;        // Settle: run at least this long
  std::string wall;             // OpenHole, RemoveWall, MoveWall
  Vec3 velocity{};              // MoveWall
  double z = 0.0;               // DeleteAbove: particles whose centre is above z are removed
};

struct OutputSpec {
  std::string directory = "out";
  double snapshot_interval = 0.0;    // simulated seconds between snapshots (0: only after each stage)
  bool contacts = false;             // contact lists in the snapshots
  double checkpoint_interval = 300;  // wall-clock seconds between checkpoints (and after each stage)
  // The stage from whose start the snapshots' `displacement` counts (Particles::x_origin); by
  // default the first open_hole stage (the gate opening), "" (no such stage): from insertion.
  std::string displacement_from;
};

// What a scene may ask for at most (docs/inputs.md, "Limits"): refused when the file is read, not
// found out hours into a run.
inline constexpr std::size_t kMaxStages = 10'000;      // each ends with a checkpoint
inline constexpr std::size_t kMaxSnapshots = 100'000;  // the stages' longest time / snapshot_interval

// The work a scene may ask for, estimated when it is read: the stages' longest simulated time
// (settles to max_time), the time step (the fixed dt, or rayleigh_fraction of the Rayleigh time of
// the smallest sphere an insert may place), the spheres the inserts may place at most (a count, or
// the solid volume in spheres of the smallest size) and their product. NaN where it cannot be told
// (a wall move without end).
struct WorkEstimate {
  double simulated_time = NAN, time_step = NAN, steps = NAN, particles = NAN, particle_steps = NAN;
};

struct Scene {
  std::string source;  // file name, or "<embedded default>"
  std::string text;    // verbatim TOML
  std::uint64_t seed = 1;
  Simulation sim;
  std::vector<Stage> stages;
  OutputSpec output;
  WorkEstimate work;
};

// Particle-steps a run takes without `demcal run --large` (docs/inputs.md, "Limits"): about a day
// on one core at 10 M particle-steps/s. A settle of max_time = 1e4 s passed this unseen.
inline constexpr double kMaxParticleSteps = 1e12;
// InputError naming the estimate when it exceeds kMaxParticleSteps and `large` is not given.
void check_work(const Scene& scene, bool large);

// Parses and validates; `source` is used in messages. Throws InputError.
Scene load_scene_text(const std::string& text, const std::string& source);
Scene load_scene_file(const std::string& path);

// The embedded default job (a small quasi-2D trapdoor: fill, settle, strike off, open gate, drain).
const std::string& default_scene_text();

}  // namespace demcal::io
