// SPDX-License-Identifier: GPL-3.0-or-later
// A read-only list of the contacts of a World (pairs and walls with overlap > 0) with their normal
// force, for output and for the contact-network measurements. Recomputed from the state, so it
// costs nothing in the step loop.
#pragma once
#include <cstdint>
#include <vector>

#include "sim/world.hpp"

namespace demcal {

struct ContactRecord {
  std::int64_t id_i;    // particle id
  std::int64_t id_j;    // particle id, or -1 - wall index for a wall contact
  double normal_force;  // N, Hertz elastic + damping as in the law
  double overlap;       // m
  Vec3 point;           // contact point (midway into the overlap)
  Vec3 normal;          // unit, j -> i
};

std::vector<ContactRecord> collect_contacts(const World& w);

}  // namespace demcal
