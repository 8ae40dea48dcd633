// SPDX-License-Identifier: GPL-3.0-or-later
// Small scenes for the verification tests: the project material (contact-model.md section 8:
// E = 3e8 Pa, nu = 0.3, rho = 2650 kg/m^3) in a large empty domain, no gravity unless asked.
#pragma once
#include <cmath>

#include "sim/simulation.hpp"

namespace demcal::testing {

inline constexpr double kE = 3e8, kNu = 0.3, kRho = 2650.0;

struct Pair {
  double e = 0.2, mu = 0.4, mu_r = 0.3;
};

// One material "sand" (index 0), its self-interaction, an optional wall material of the same type.
inline Simulation make_sim(Pair p, double dt, Vec3 gravity = {0, 0, 0}, double half = 0.05) {
  Simulation s;
  Domain d;
  d.lo = {-half, -half, -half};
  d.hi = {half, half, half};
  s.set_domain(d);
  Settings st;
  st.dt = dt;
  st.gravity = gravity;
  st.threads = 1;
  s.set_settings(st);
  s.add_material({"sand", kE, kNu, kRho});
  s.set_interaction(MaterialId{0}, MaterialId{0}, {.restitution = p.e, .friction = p.mu, .rolling_friction = p.mu_r});
  return s;
}

inline double sphere_mass(double r) { return kRho * 4.0 / 3.0 * M_PI * r * r * r; }

}  // namespace demcal::testing
