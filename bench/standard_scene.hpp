// SPDX-License-Identifier: GPL-3.0-or-later
// The standard throughput scene of `demcal bench` (issue: DEM core, Speed): N spheres of
// 1.8-3.0 mm (uniform by number) with the paper's parameters (E = 3e8 Pa, nu = 0.3,
// rho = 2650 kg/m^3, e = 0.2, mu = 0.4, mu_r = 0.3, dt = 0.2 Rayleigh time of the smallest
// sphere) settled under gravity in a box: a quasi-2D slab 300 mm wide and 7.5 mm thick, or a
// square 3-D box whose side is about the settled height.
#pragma once
#include "sim/simulation.hpp"

namespace demcal::bench {

struct StandardScene {
  long long particles = 20000;
  bool three_d = false;
  unsigned seed = 7;
};

// The box with N spheres on a jittered lattice above the floor, not yet settled.
Simulation make_standard_scene(const StandardScene& s);

}  // namespace demcal::bench
