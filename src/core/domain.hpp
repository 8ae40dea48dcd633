// SPDX-License-Identifier: GPL-3.0-or-later
// The simulation domain: an axis-aligned box that bounds the cell grid. Along a periodic axis the
// box length is the period; along other axes a particle whose centre leaves the box is removed
// (counted, as LIGGGHTS does with "lost" atoms).
#pragma once
#include <array>

#include "core/vec3.hpp"

namespace demcal {

struct Domain {
  Vec3 lo{}, hi{};
  std::array<bool, 3> periodic{false, false, false};

  double length(int a) const { return hi[a] - lo[a]; }
  bool any_periodic() const { return periodic[0] || periodic[1] || periodic[2]; }
  bool contains(const Vec3& p) const {
    for (int a = 0; a < 3; ++a)
      if (!periodic[a] && (p[a] < lo[a] || p[a] > hi[a])) return false;
    return true;
  }
};

}  // namespace demcal
