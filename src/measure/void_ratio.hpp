// SPDX-License-Identifier: GPL-3.0-or-later
// Void ratio of a packing in a measurement region (issue 4, Table 1 of the paper):
//   e = (V_region - V_solid) / V_solid,   porosity n = e / (1 + e)
// where V_solid is the volume of the spheres inside the axis-aligned box region: spheres wholly
// inside count fully; a sphere cut by the box's faces counts with the part inside, integrated over
// the box face-parallel plane as the length of its vertical chord inside [z0, z1] on a midpoint
// grid of `cut_grid` x `cut_grid` cells across the sphere (relative error of a cut sphere's volume
// about 1e-3 at the default 64). Choose the region clear of the walls (a wall-adjacent layer is
// looser) and of the free surface (above it there are no grains); the sinkhole test will report
// the whole layer's ratio beside it for comparison.
#pragma once
#include <vector>

#include "core/vec3.hpp"

namespace demcal::measure {

struct Box3 {
  Vec3 lo, hi;
  double volume() const { return (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z); }
};

struct VoidRatio {
  double solid_volume = 0.0;   // m^3 inside the region
  double region_volume = 0.0;  // m^3
  double void_ratio = 0.0;
  double porosity = 0.0;
  int whole = 0, cut = 0;  // spheres wholly inside / cut by the region's faces
};

// Throws InputError for an empty region or mismatched arrays.
VoidRatio void_ratio(const std::vector<Vec3>& x, const std::vector<double>& radius, const Box3& region,
                     int cut_grid = 64);

// The volume of the sphere (c, r) inside the box (exact for spheres wholly inside or outside).
double sphere_volume_in_box(const Vec3& c, double r, const Box3& b, int cut_grid = 64);

}  // namespace demcal::measure
