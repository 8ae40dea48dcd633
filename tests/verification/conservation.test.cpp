// SPDX-License-Identifier: GPL-3.0-or-later
// Conservation laws: energy for e = 1, mu = 0 over many collisions; linear and angular momentum
// for a frictional, rolling-resistant, damped cluster (exact up to round-off: the pair forces are
// antisymmetric and the torque arms c_i + c_j equal the centre distance).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/contacts.hpp"
#include "support/report.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {

// Random gas of spheres, radii 1-1.5 mm, in a cube of side L centred at the origin.
std::vector<ParticleSpec> gas(int n, double L, double speed, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<ParticleSpec> out;
  while (static_cast<int>(out.size()) < n) {
    const double r = 1e-3 + 0.25e-3 * (u(rng) + 1.0);
    Vec3 x{u(rng) * (0.5 * L - r), u(rng) * (0.5 * L - r), u(rng) * (0.5 * L - r)};
    bool free = true;
    for (const auto& o : out) free = free && norm(x - o.x) > r + o.radius + 1e-5;
    if (free) out.push_back({x, r, 0, {speed * u(rng), speed * u(rng), speed * u(rng)}, {}});
  }
  return out;
}

double elastic_energy(const World& w) {
  // U = 8/15 E* sqrt(R*) delta^(5/2) per contact.
  double u = 0.0;
  const auto& P = w.particles;
  std::vector<double> radius_of(w.next_id);
  for (std::size_t i = 0; i < P.size(); ++i) radius_of[P.id[i]] = P.radius[i];
  for (const auto& c : collect_contacts(w)) {
    const double ri = radius_of[c.id_i];
    const double r_eff = c.id_j >= 0 ? ri * radius_of[c.id_j] / (ri + radius_of[c.id_j]) : ri;
    u += 8.0 / 15.0 * w.pair_law[0].e_star * std::sqrt(r_eff) * std::pow(c.overlap, 2.5);
  }
  return u;
}

}  // namespace

TEST(Conservation, ElasticFrictionlessGasKeepsItsEnergy) {
  // 60 spheres in a closed box, e = 1, mu = mu_r = 0, no gravity, dt = 1e-6 s (5 % of t_R):
  // velocity Verlet is symplectic; the energy error per collision is O(dt^2) (6e-6 for one
  // head-on collision at this dt). Stated tolerance: 1e-4 relative drift over >= 500 collisions (measured 1.5e-5 over
  // 1177).
  const double L = 0.02;
  Simulation s = make_sim({1.0, 0.0, 0.0}, 1e-6, {0, 0, 0}, 0.02);
  for (Wall& w : make_box("box", {-L / 2, -L / 2, -L / 2}, {L / 2, L / 2, L / 2}, 0, false)) s.add_wall(w);
  s.add_particles(gas(60, L, 0.8, 3));
  const double e0 = s.kinetic_energy() + elastic_energy(s.world());
  long collisions = 0;
  long last_contacts = 0;
  double worst = 0.0;
  for (int k = 0; k < 100000; ++k) {
    s.step();
    const long c = s.contact_count();
    if (c > last_contacts) collisions += c - last_contacts;
    last_contacts = c;
    if (k % 1000 == 999) worst = std::max(worst, std::fabs(s.kinetic_energy() + elastic_energy(s.world()) - e0) / e0);
  }
  EXPECT_GE(collisions, 500);
  EXPECT_LT(worst, 1e-4) << collisions << " collisions";
  report("e=1, mu=0 gas, " + std::to_string(collisions) + " collisions: max abs(E - E0) / E0", worst, 0.0, 1e-4);
}

TEST(Conservation, LinearAndAngularMomentumOfAFrictionalCluster) {
  // e = 0.5, mu = 0.4, mu_r = 0.3, no walls, no gravity: a converging cloud collides (50 ms).
  Simulation s = make_sim({0.5, 0.4, 0.3}, 2e-6, {0, 0, 0}, 0.05);
  auto specs = gas(60, 0.012, 0.2, 11);
  for (auto& p : specs) {
    p.v += -30.0 * p.x;  // converge onto the centre (arrival after ~33 ms)
    p.omega = {100.0 * p.x.y / 0.01, -50.0, 30.0};
  }
  s.add_particles(specs);
  auto momenta = [&](Vec3& p, Vec3& l) {
    const auto& P = s.world().particles;
    p = {};
    l = {};
    for (std::size_t i = 0; i < P.size(); ++i) {
      p += P.mass[i] * P.v[i];
      l += P.mass[i] * cross(P.x[i], P.v[i]) + (1.0 / P.inv_inertia[i]) * P.omega[i];
    }
  };
  Vec3 p0, l0, p1, l1;
  momenta(p0, l0);
  double ref_p = 0, ref_l = 0;
  for (std::size_t i = 0; i < s.world().particles.size(); ++i) {
    ref_p += s.world().particles.mass[i] * norm(s.world().particles.v[i]);
    ref_l += s.world().particles.mass[i] * norm(cross(s.world().particles.x[i], s.world().particles.v[i]));
  }
  long contact_steps = 0;
  for (int k = 0; k < 25000; ++k) {
    s.step();
    contact_steps += s.contact_count();
  }
  momenta(p1, l1);
  EXPECT_GT(contact_steps, 5000);  // it really collided: ~ 300 collisions of ~40 steps each
  report("frictional cluster: norm(P - P0) / sum m norm(v)", norm(p1 - p0) / ref_p, 0.0, 1e-12);
  report("frictional cluster: norm(L - L0) / sum m norm(x cross v)", norm(l1 - l0) / ref_l, 0.0, 1e-12);
  EXPECT_LT(norm(p1 - p0), 1e-12 * ref_p);
  EXPECT_LT(norm(l1 - l0), 1e-12 * ref_l);
}
