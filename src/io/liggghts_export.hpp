// SPDX-License-Identifier: GPL-3.0-or-later
// Export of a demcal World as a LIGGGHTS 3.8 run: a data file (atoms and velocities), STL files
// for the plates and an input deck with the same contact model, materials, walls, time step and
// gravity. It exists so that LIGGGHTS can be timed (or compared) on exactly the state demcal
// runs, e.g. a sinkhole case's packing with its gate opened (bench/liggghts_on_cases.sh).
//
// What carries over exactly: positions (wrapped into the box along periodic axes), radii,
// densities, velocities and spins; every material and material pair (Young's modulus, Poisson
// ratio; restitution, sliding and rolling friction); axis-aligned planes (primitive walls), plates
// with their holes (triangulated, hole open or as a separate gate mesh) and cylinders along a
// coordinate axis (128 flat facets around, each touching the true surface along its midline); a
// plate or cylinder moving at a constant velocity through the whole run (the lifting cylinder's
// lift: fix move/mesh, linear); sinks that are a slab at one end of the domain (the LIGGGHTS box
// ends at the sink's inner face, so a particle is lost where demcal would remove it). What does
// not: contact histories (LIGGGHTS starts every contact afresh), the neighbour skin (given
// explicitly), the cylinder's roundness between facet midlines (at most r (1 / cos(pi / 128) - 1),
// 4.5 um at r = 15 mm). States that cannot be expressed this way (moving planes, a motion that
// starts or stops within the run, a wall removed within it, tilted walls, cylinders in a periodic
// domain, sinks inside the domain, pair laws without tangential damping) are refused with the
// reason.
#pragma once
#include <string>

#include "sim/world.hpp"

namespace demcal::io {

struct LiggghtsExportOptions {
  std::string directory;    // created if missing; gets in.demcal, data.demcal and wall_*.stl
  bool open_holes = false;  // treat every hole as open (the gate removed at the exported time)
  double skin = 0.0;        // neighbour skin, m; 0 = the World's skin
  long long steps = 20000;  // steps the deck runs
  long long chunk = 1000;   // the deck runs in chunks of this many steps (one "Loop time" line each)
  int replicate = 1;        // copies of the particles along every periodic axis (the period grows as much):
                            // LIGGGHTS 3.8's mesh walls abort ("assertion failed", region_neighbor_list_I.h)
                            // in a periodic slab as thin as the sinkhole's 7.5 mm; 2 copies run
  std::string source;       // named in the deck's header
};

struct LiggghtsExportSummary {
  std::size_t atoms = 0;
  int atom_types = 0;
  int primitive_walls = 0;
  int meshes = 0;
  int triangles = 0;
  std::size_t left_out = 0;  // particles already past a sink face (demcal removes them at the next step)
};

LiggghtsExportSummary export_liggghts(const World& w, const LiggghtsExportOptions& o);

}  // namespace demcal::io
