// SPDX-License-Identifier: GPL-3.0-or-later
// Typed handles of a scene's materials and walls. Each is an index that Simulation hands out
// (add_material / material_index, add_wall / wall_index) and takes back, so that a wall cannot be
// passed where a material is meant, nor a bare number where either is: building one from an int
// is explicit (MaterialId{0}).
#pragma once

namespace demcal {

struct MaterialId {
  int index = 0;
  constexpr MaterialId() = default;
  constexpr explicit MaterialId(int i) : index(i) {}
  constexpr bool operator==(const MaterialId&) const = default;
};

struct WallId {
  int index = 0;
  constexpr WallId() = default;
  constexpr explicit WallId(int i) : index(i) {}
  constexpr bool operator==(const WallId&) const = default;
};

}  // namespace demcal
