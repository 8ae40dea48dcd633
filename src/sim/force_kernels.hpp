// SPDX-License-Identifier: GPL-3.0-or-later
// The loops of one step that are not the contact laws: the pairs' overlap test, gather and scatter,
// the walls' touch test and scatter, and the integration, over plain arrays, so that each is
// compiled once per instruction set (core/dispatch.hpp) as the laws are. The pairs' and walls'
// gathers and scatters are scalar code, which in the x86-64-v3 and v4 clones takes VEX's
// three-operand forms (no register copies) and AVX-512's 32 registers (fewer spills); a wall
// block's geometry and its force and torque run in SIMD lanes beside its law; the force reset, the
// kicks and the drift run in vector registers, the kicks and the drift four slots at a time (two in
// the SSE2 clone). With the v3 clone a step of the standard scene takes 18 % fewer instructions than before
// these kernels (results/bench/force_kernels.md).
// Every clone gives the same bits: no FMA contraction, and each element is formed by the same
// operations in the same order as the Vec3 expressions of the scalar code.
// Simulation (sim/simulation.cpp) owns the threads, the lists and the scratch, and calls these on
// each thread's slot range.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "contact/contact_batch.hpp"
#include "contact/contact_law.hpp"
#include "contact/material.hpp"
#include "core/vec3.hpp"
#include "walls/wall.hpp"

namespace demcal::forces {

// A contribution to a slot that another thread owns: applied by the owner after the barrier.
struct Queued {
  int j;
  Vec3 f, t;
};
// The largest overlap ratio past the limit that a pass met: the pair (i, j), or for a wall i and
// the wall's index in j.
struct Worst {
  double ratio = 0.0;
  int i = -1, j = -1;
  bool wall = false;
};

// The particle arrays a force pass reads and writes (Particles' data, by slot). The arrays are
// distinct.
struct ParticleArrays {
  const Vec3* x;
  Vec3* v;
  Vec3* omega;
  const double* radius;
  const double* mass;
  const int* material;
  Vec3* force;
  Vec3* torque;
};

// The pair list (neighbor/neighbor_list.hpp's PairList) as arrays; shift is null unless an axis is
// periodic. prefetch_history: prefetch each touching pair's history and its partner's state a few
// contacts ahead of its gather, and the partner's force and torque ahead of the scatter
// (prefetch_pair_histories says where).
struct PairArrays {
  const int* offset;
  const int* partner;
  const int* row;  // the i of each pair (PairList::row)
  const Vec3* shift;
  std::uint8_t* touching;
  ContactHistory* history;
  bool prefetch_history = false;
};

// Whether a pair list of `pairs` listed pairs has its histories prefetched: where they outgrow the
// caches the gather can wait on them. Measured (results/bench/history_prefetch_lab.md) on the
// lab's 100 mm cylinder (12.7 MB of histories): no faster on a quiet machine (1.006x on one
// thread, 0.99x on two), 1.06x with a second run on the other core, 1.2-1.5x in this VM's slow
// spells (its memory contended); the standard scene (3.7 MB) no faster, for 3 % more
// instructions. Set between the two.
inline bool prefetch_pair_histories(std::size_t pairs) { return pairs * sizeof(ContactHistory) > (8u << 20); }

// The laws a force pass applies: pair_law[material_i * nmat + material_j] (one material: pair_law[0]
// for every contact), through `batch` for pairs and `law_batch` for walls (contact/registry.hpp).
struct Laws {
  const PairLaw* pair_law;
  int nmat;
  double dt;
  double overlap_limit;
  void (*batch)(ContactBatch&, int n, double dt);
  void (*law_batch)(LawBatch&, int n, double dt);
};

// force = m g, torque = 0 for slots [lo, hi).
void start_forces(Vec3* force, Vec3* torque, const double* mass, int lo, int hi, const Vec3& g);

// Pass 1 over the pairs of the rows [lo, hi), in one loop over the pairs (a loop per row waited on
// the mispredicted end of each short row: 2-3 % of a step), branch-free: which listed pairs
// overlap. Their pair index (times 2, plus 1 if the pair touched at the last pass) goes to list;
// the touching flags become this pass's. Returns the number of touching pairs. The history of a pair is reset
// when it starts touching again (the same as resetting it when it separates, as LIGGGHTS does for
// walls).
int pair_overlaps(const PairArrays& l, const ParticleArrays& p, int lo, int hi, int* list);

// Pass 2 over the m touching pairs of pass 1, in blocks: gather the pairs' state into the block,
// the law in SIMD lanes, scatter histories, forces and torques back in list order; a partner slot
// at or past `hi` (another thread's) is queued. The worst overlap past the limit goes to worst.
void pair_contacts(const PairArrays& l, const ParticleArrays& p, const Laws& laws, const int* list, int m, int hi,
                   ContactBatch& b, std::vector<Queued>& queue, Worst& worst);

// One wall's contacts among its candidates cand[q0, q1) (ascending slots): the touch test (pass 1,
// branch-free, the wall's flags and its list of touching candidates with their WallTouch), then the
// law in blocks and the scatter. wall_index names the wall in worst. Returns the contacts.
struct WallState {
  const Wall* wall;
  int wall_index;
  Vec3 offset;     // the wall's displacement now
  Vec3 velocity;   // its velocity now
  bool hole_open;  // its hole, if any, open now
  ContactHistory* history;
  std::uint8_t* touching;
};
int wall_contacts(const WallState& w, const ParticleArrays& p, const Laws& laws, const int* cand, int q0, int q1,
                  int* list, WallTouch* touches, LawBatch& b, Worst& worst);

// v += half_kick F / m, omega += half_kick T / I for slots [lo, hi) (the step's closing half kick).
void half_kick(Vec3* v, Vec3* omega, const Vec3* force, const Vec3* torque, const double* inv_mass,
               const double* inv_inertia, int lo, int hi, double half_kick);

// The step's opening half kick and drift for slots [lo, hi): v += (dt/2) F / m, x += dt v,
// omega += (dt/2) T / I; returns whether a slot moved more than sqrt(limit2) from x_ref (bit 0) or
// left the finite numbers (bit 1).
int kick_drift(Vec3* x, Vec3* v, Vec3* omega, const Vec3* force, const Vec3* torque, const double* inv_mass,
               const double* inv_inertia, const Vec3* x_ref, int lo, int hi, double dt, double limit2);

}  // namespace demcal::forces
