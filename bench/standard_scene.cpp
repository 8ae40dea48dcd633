// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench/standard_scene.hpp"

#include <cmath>
#include <random>

#include "sim/insertion.hpp"

namespace demcal::bench {

Simulation make_standard_scene(const StandardScene& s) {
  const double dmin = 1.8e-3, dmax = 3.0e-3;
  const double mean_volume = M_PI / 6.0 * (std::pow(dmax, 4) - std::pow(dmin, 4)) / (4.0 * (dmax - dmin));
  const double settled_volume = s.particles * mean_volume / 0.6;
  double wx, wy;
  if (s.three_d) {
    wx = wy = std::cbrt(settled_volume);
  } else {
    wx = 0.300;
    wy = 0.0075;
  }
  // Random non-overlapping insertion at a solid fraction of 0.3 (as LIGGGHTS insert/pack in the
  // anchor deck); the spheres then fall and settle. A lattice would stack into columns instead.
  const double height = s.particles * mean_volume / (0.3 * wx * wy);

  Simulation sim;
  Domain d;
  d.lo = {-0.5 * wx - 0.002, -0.002, -0.002};
  d.hi = {0.5 * wx + 0.002, wy + 0.002, height + 0.01};
  sim.set_domain(d);
  Settings st;
  st.rayleigh_fraction = 0.2;
  sim.set_settings(st);
  const MaterialId sand = sim.add_material({"sand", 3e8, 0.3, 2650.0});
  sim.set_interaction(sand, sand, {.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.3});
  for (Wall& w : make_box("box", {-0.5 * wx, 0, 0}, {0.5 * wx, wy, height}, sand.index, true)) sim.add_wall(w);
  sim.mutable_world().rng.seed(s.seed);
  InsertSpec in;
  in.material = "sand";
  in.sizes = {dmin, dmax, {}, {}};
  in.region.lo = {-0.5 * wx, 0, 0};
  in.region.hi = {0.5 * wx, wy, height};
  in.count = s.particles;
  insert_particles(sim, in);
  return sim;
}

}  // namespace demcal::bench
