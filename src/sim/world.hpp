// SPDX-License-Identifier: GPL-3.0-or-later
// The complete, checkpointable state of a DEM run: particles, materials and pair laws, walls and
// their contact histories, the neighbour list with its contact histories, time, counters and the
// random generator. Everything a restored run needs to continue bit for bit is in here; the
// Simulation (simulation.hpp) only adds scratch space and observers.
#pragma once
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "contact/contact_law.hpp"
#include "contact/material.hpp"
#include "core/domain.hpp"
#include "core/particles.hpp"
#include "neighbor/neighbor_list.hpp"
#include "walls/wall.hpp"

namespace demcal {

struct Settings {
  double dt = 0.0;                     // s; 0 = rayleigh_fraction * smallest Rayleigh time
  double rayleigh_fraction = 0.2;      // used when dt = 0
  double max_rayleigh_fraction = 0.5;  // larger time steps are refused
  Vec3 gravity{0.0, 0.0, -9.81};       // m/s^2
  double skin = 0.0;                   // m; 0 = 0.25 of the largest diameter present at the first step
  int sort_every = 20;                 // spatial sort every this many neighbour rebuilds (0 = never)
  double max_overlap_fraction = 0.1;   // stop when an overlap exceeds this fraction of the smaller radius
  int threads = 0;                     // OpenMP threads (0 = default_thread_count())
};

// Particles whose centre enters the box are removed (the gate opening's outflow).
struct SinkRegion {
  std::string name;
  Vec3 lo{}, hi{};
  bool contains(const Vec3& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
};

// An oscillation of the whole box, simulated in the box's frame: the walls stay where they are and
// every particle feels the inertial force -m a_box(t) on top of gravity, which is exact for a rigid
// box. For start <= t < end (whole cycles) the box accelerates as
//   a_box(t) = amplitude w^2 sin(w tau),  tau = t - start, w = 2 pi frequency,
// so its velocity amplitude w (1 - cos(w tau)) starts and ends each cycle at zero, and it moves
// u(tau) = amplitude (w tau - sin(w tau)), 2 pi amplitude per cycle (immaterial in its own frame).
// The acceleration is continuous at both ends (no jolt the integrator would smear over a step); its
// peak over g is the tap intensity Gamma. One cycle is one tap: pressed for half a cycle, then
// pulled down faster than g when Gamma > 1.
struct BoxShaking {
  Vec3 amplitude{};               // m
  double frequency = 0.0;         // Hz
  double start = 0.0, end = 0.0;  // s; no shaking outside [start, end)
  Vec3 acceleration(double t) const {
    if (!(t >= start && t < end)) return {};
    const double w = 2.0 * 3.14159265358979323846 * frequency;
    return (w * w * std::sin(w * (t - start))) * amplitude;
  }
};

struct RemovalRecord {
  double time;
  std::int64_t id;
  double mass;
  int sink;  // index of the sink region, -1 = left the domain, -2 = removed on request
};

struct World {
  std::string contact_model = "hertz_mindlin_epsd2";  // a row of contact/registry.cpp
  Particles particles;
  std::vector<Material> materials;
  std::vector<std::vector<Interaction>> interactions;  // as given; [a][b], symmetric
  std::vector<std::vector<bool>> interaction_given;
  std::vector<PairLaw> pair_law;  // [a * materials.size() + b]
  std::vector<Wall> walls;
  std::vector<std::vector<ContactHistory>> wall_history;  // [wall][particle slot], valid where touching
  std::vector<std::vector<std::uint8_t>> wall_touching;   // [wall][particle slot]: overlapped at the last pass
  std::vector<std::vector<int>> wall_candidates;          // [wall] slots within reach at the last rebuild
  std::vector<Vec3> wall_offset_ref;                      // wall displacement at the last rebuild
  std::vector<SinkRegion> sinks;
  Domain domain;
  Settings settings;
  BoxShaking shaking;

  double dt = 0.0;
  double skin = 0.0;
  double time = 0.0;
  std::int64_t step = 0;
  std::int64_t next_id = 0;
  std::int64_t rebuilds = 0;
  bool forces_valid = false;  // forces in `particles` belong to the current positions

  PairList pairs;
  std::vector<Vec3> x_ref;  // positions at the last rebuild
  std::vector<RemovalRecord> removed;
  std::mt19937_64 rng{1};

  int material_count() const { return static_cast<int>(materials.size()); }
  const PairLaw& law(int a, int b) const { return pair_law[a * materials.size() + b]; }
};

// Mass-weighted rms translational speed, sqrt(2 KE / M) (the settling criterion of the LIGGGHTS
// anchor decks); 0 without particles.
inline double rms_speed(const World& w) {
  double m = 0.0, e = 0.0;
  for (std::size_t i = 0; i < w.particles.size(); ++i) {
    m += w.particles.mass[i];
    e += w.particles.mass[i] * norm2(w.particles.v[i]);
  }
  return m > 0 ? std::sqrt(e / m) : 0.0;
}

}  // namespace demcal
