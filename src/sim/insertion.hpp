// SPDX-License-Identifier: GPL-3.0-or-later
// Random sequential insertion of a size distribution into a region without overlaps, up to a
// particle count or a solid volume. Sizes are drawn first and placed largest first (large spheres
// are the hardest to fit); each sphere gets up to `attempts` random positions. Particles already
// in the simulation and the region's walls are respected (spheres lie wholly inside the region).
#pragma once
#include <random>
#include <string>
#include <vector>

#include "sim/simulation.hpp"

namespace demcal {

// Diameters either uniform in [d_min, d_max] by number, or a table of diameters with mass
// fractions (converted to number fractions, proportional to fraction / d^3).
struct SizeDistribution {
  double d_min = 0.0, d_max = 0.0;
  std::vector<double> table_diameter;
  std::vector<double> table_mass_fraction;

  bool is_table() const { return !table_diameter.empty(); }
  double smallest() const;
  double largest() const;
  double sample(std::mt19937_64& rng) const;
  void validate(const std::string& where) const;  // InputError naming `where`
};

enum class RegionShape { Box, Cylinder };

struct InsertRegion {
  RegionShape shape = RegionShape::Box;
  Vec3 lo{}, hi{};      // box; for a cylinder the z range is [lo.z, hi.z]
  Vec3 center{};        // cylinder axis (parallel to z) through (center.x, center.y)
  double radius = 0.0;  // cylinder radius
  double volume() const;
};

struct InsertSpec {
  std::string material;
  SizeDistribution sizes;
  InsertRegion region;
  long long count = 0;        // stop after this many particles (0 = use solid_volume)
  double solid_volume = 0.0;  // m^3 of solid to insert (when count = 0)
  Vec3 velocity{};
  int attempts = 2000;  // random positions tried per sphere
};

struct InsertReport {
  long long requested = 0;
  long long placed = 0;
  double solid_volume = 0.0;
};

// A solid volume that cannot fit is refused before anything is drawn (a huge one drew sizes until
// memory ran out): no packing of spheres exceeds 0.74 of the region (a count is bounded by the
// config reader, and one that does not fit is reported after placing what fits). InputError.
// insert_particles checks it; a scene's reader too, when the file is read.
void check_solid_volume_fits(const InsertSpec& spec);

// Inserts into `sim` using the world's random generator. Throws InputError when fewer than all
// requested spheres fit, with the count placed and what to change.
InsertReport insert_particles(Simulation& sim, const InsertSpec& spec);

}  // namespace demcal
