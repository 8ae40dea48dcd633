// SPDX-License-Identifier: GPL-3.0-or-later
// Materials and per-pair contact parameters (LIGGGHTS conventions, contact-model.md section 2).
// Young's modulus, Poisson ratio and density belong to a material; restitution, sliding and
// rolling friction belong to a material *pair* and are never mixed: every pair that can touch
// must be given explicitly. A wall has a material like a particle (a wall is elastic).
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "contact/lane.hpp"

namespace demcal {

struct Material {
  std::string name;
  double youngs_modulus = 0.0;  // Pa
  double poisson_ratio = 0.0;   // -
  double density = 0.0;         // kg/m^3 (unused for walls)
};

// The interaction parameters of one material pair, as given by the user.
struct Interaction {
  double restitution = 0.5;        // e in (0, 1]
  double friction = 0.5;           // mu (Coulomb, sliding)
  double rolling_friction = 0.0;   // mu_r (EPSD2 torque cap mu_r R* |F_n|; CDT torque mu_r R* F_n,el)
  bool tangential_damping = true;  // LIGGGHTS default
  // hooke_history only: the linear springs, N/m (tangential 0 = 2/7 of the normal, LAMMPS's default)
  double normal_stiffness = 0.0;
  double tangential_stiffness = 0.0;
};

// Everything the hot loop needs for one pair, precomputed once.
struct PairLaw {
  double e_star = 0.0;            // effective Young's modulus E*
  double g_star = 0.0;            // effective shear modulus G*
  double friction = 0.0;          // mu
  double rolling_friction = 0.0;  // mu_r
  double damping_n = 0.0;         // gamma_n = damping_n * sqrt(a m*)
  double damping_t = 0.0;         // gamma_t = damping_t * sqrt(a m*)
  double k_n = 0.0, k_t = 0.0;    // hooke_history: the linear springs, N/m
  double damping_hooke = 0.0;     // hooke_history: c_n = damping_hooke * sqrt(k_n m*) = -2 beta sqrt(k_n m*)
  bool defined = false;
};

// beta = ln e / sqrt(ln^2 e + pi^2); beta = 0 for e = 1 (contact-model.md section 3).
inline double restitution_beta(double e) {
  const double le = std::log(e);
  return le / std::sqrt(le * le + M_PI * M_PI);
}

inline double effective_youngs(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
}

// 1/G* = 2(2-nu_a)(1+nu_a)/Y_a + 2(2-nu_b)(1+nu_b)/Y_b (Di Renzo & Di Maio 2005 form).
inline double effective_shear(const Material& a, const Material& b) {
  return 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
                2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
}

inline PairLaw make_pair_law(const Material& a, const Material& b, const Interaction& in) {
  PairLaw p;
  p.e_star = effective_youngs(a, b);
  p.g_star = effective_shear(a, b);
  p.friction = in.friction;
  p.rolling_friction = in.rolling_friction;
  const double beta = restitution_beta(in.restitution);
  // gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*), S_n = 2 E* a  ->  factor sqrt(2 E*) pulled out.
  p.damping_n = -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(2.0 * p.e_star);
  // gamma_t = -2 sqrt(5/6) beta sqrt(k_t m*), k_t = 8 G* a.
  p.damping_t = in.tangential_damping ? -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(8.0 * p.g_star) : 0.0;
  p.k_n = in.normal_stiffness;
  p.k_t = in.tangential_stiffness > 0.0 ? in.tangential_stiffness : 2.0 / 7.0 * in.normal_stiffness;
  p.damping_hooke = -2.0 * beta;
  p.defined = true;
  return p;
}

// PairLaw's numbers in the form the laws read (contact/lane.hpp).
inline LaneParams lane_params(const PairLaw& p) {
  return {p.e_star, p.g_star, p.friction, p.rolling_friction, p.damping_n, p.damping_t, p.k_n, p.k_t, p.damping_hooke};
}

// Rayleigh time of a sphere of radius r (contact-model.md section 7).
inline double rayleigh_time(const Material& m, double r) {
  const double g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return M_PI * r * std::sqrt(m.density / g) / (0.1631 * m.poisson_ratio + 0.8766);
}

}  // namespace demcal
