#include "bench/standard_scene.hpp"

#include <cmath>
#include <random>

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
  // Lattice: spacing a in x and y, staggered layers; height follows from the count.
  const double a = 1.04 * dmax;
  const int nx = static_cast<int>(std::floor((wx - dmax) / a)) + 1;
  const int ny = std::max(1, static_cast<int>(std::floor((wy - dmax) / a)) + 1);
  const long long per_layer = static_cast<long long>(nx) * ny;
  const long long layers = (s.particles + per_layer - 1) / per_layer;
  const double height = (layers + 1) * a;

  Simulation sim;
  Domain d;
  d.lo = {-0.5 * wx - 0.002, -0.002, -0.002};
  d.hi = {0.5 * wx + 0.002, wy + 0.002, height + 0.01};
  sim.set_domain(d);
  Settings st;
  st.rayleigh_fraction = 0.2;
  sim.set_settings(st);
  const int sand = sim.add_material({"sand", 3e8, 0.3, 2650.0});
  sim.set_interaction(sand, sand, {0.2, 0.4, 0.3, true});
  for (Wall& w : make_box("box", {-0.5 * wx, 0, 0}, {0.5 * wx, wy, height}, sand, true)) sim.add_wall(w);

  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<ParticleSpec> specs;
  const double yspan = wy - dmax, y0 = 0.5 * dmax;
  for (long long k = 0; k < s.particles; ++k) {
    const long long layer = k / per_layer, in = k % per_layer;
    const int ix = static_cast<int>(in % nx), iy = static_cast<int>(in / nx);
    const double r = 0.5 * (dmin + (dmax - dmin) * u(rng));
    const double jitter = 0.01 * a * (u(rng) - 0.5);
    double x = -0.5 * wx + 0.5 * dmax + ix * a + (layer % 2 ? 0.25 * a : 0.0) + jitter;
    x = std::min(x, 0.5 * wx - 0.5 * dmax);
    const double y = ny == 1 ? 0.5 * wy : y0 + (yspan * iy) / std::max(1, ny - 1);
    const double z = 0.5 * dmax + 0.001 + layer * a;
    specs.push_back({{x, y, z}, r, sand, {0, 0, 0}, {}});
  }
  sim.add_particles(specs);
  return sim;
}

}  // namespace demcal::bench
