// SPDX-License-Identifier: GPL-3.0-or-later
// Displacement grid, strain field and contact statistics against exact values: a prescribed rigid
// displacement is returned exactly on every node, a linear displacement field gives its constant
// strain exactly (central differences are exact for linear fields), and the strong-contact rule of
// the paper (F > 2 x mean) on a hand-computed example.
#include <gtest/gtest.h>

#include <random>

#include "measure/contact_stats.hpp"
#include "measure/displacement_grid.hpp"
#include "measure/strain.hpp"

using namespace demcal;
using namespace demcal::measure;

namespace {

// Random "grain centres" over a 100 x 50 mm window.
std::vector<Vec3> scatter(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-0.05, 0.05), uz(0.0, 0.05), uy(0.0, 0.0075);
  std::vector<Vec3> x(n);
  for (auto& p : x) p = {ux(rng), uy(rng), uz(rng)};
  return x;
}

}  // namespace

TEST(DisplacementGrid, RigidDisplacementIsReturnedExactlyOnEveryValidNode) {
  const auto ref = scatter(4000, 3);
  std::vector<Vec3> now = ref;
  const Vec3 d{0.7e-3, 0.0, -1.3e-3};
  for (auto& p : now) p += d;
  DisplacementGrid g = make_displacement_grid(-0.045, 0.0025, 0.005, 0.005, 19, 10);
  gather_particle_displacements(g, ref, now, {}, 0.010);
  int valid = 0;
  for (std::size_t k = 0; k < g.u.size(); ++k) {
    if (!g.valid[k]) continue;
    ++valid;
    EXPECT_NEAR(g.u[k], d.x, 1e-15);
    EXPECT_NEAR(g.w[k], d.z, 1e-15);
  }
  EXPECT_EQ(valid, 19 * 10);  // 4000 grains: every 10 mm window holds some
}

TEST(DisplacementGrid, SelectionAndEmptyWindows) {
  // Two grains, one included: only nodes whose window holds the included grain are valid.
  const std::vector<Vec3> ref = {{0.0, 0, 0.01}, {0.02, 0, 0.01}}, now = {{0.0, 0, 0.009}, {0.02, 0, 0.0}};
  DisplacementGrid g = make_displacement_grid(-0.01, 0.01, 0.01, 0.01, 4, 1);
  gather_particle_displacements(g, ref, now, {1, 0}, 0.010);
  EXPECT_FALSE(g.valid[0]);  // x = -10 mm: window [-15, -5] mm is empty
  EXPECT_TRUE(g.valid[1]);   // x = 0
  EXPECT_NEAR(g.w[1], -0.001, 1e-15);
  EXPECT_FALSE(g.valid[3]);  // x = 20 mm: only the excluded grain
}

TEST(StrainField, LinearDisplacementGivesItsConstantStrainExactly) {
  // u = a x + b z, w = c x + d z: exx = a, ezz = d, exz = (b + c) / 2.
  const double a = 2e-3, b = -1e-3, c = 3e-3, d = -4e-3;
  DisplacementGrid g = make_displacement_grid(0.0, 0.0, 0.005, 0.004, 9, 7);
  for (int j = 0; j < g.nz; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = g.index(i, j);
      g.u[k] = a * g.x(i) + b * g.z(j);
      g.w[k] = c * g.x(i) + d * g.z(j);
      g.valid[k] = 1;
    }
  g.valid[g.index(4, 3)] = 0;  // a hole: its neighbours fall back to one-sided differences
  const StrainField s = strain_field(g);
  for (std::size_t k = 0; k < s.exx.size(); ++k) {
    if (!s.valid[k]) continue;
    EXPECT_NEAR(s.exx[k], a, 1e-12);
    EXPECT_NEAR(s.ezz[k], d, 1e-12);
    EXPECT_NEAR(s.exz[k], 0.5 * (b + c), 1e-12);
    EXPECT_NEAR(s.volumetric[k], a + d, 1e-12);
    EXPECT_NEAR(s.max_shear[k], std::sqrt((a - d) * (a - d) + (b + c) * (b + c)), 1e-12);
  }
  EXPECT_FALSE(s.valid[g.index(4, 3)]);
}

TEST(ContactStats, HandComputedExample) {
  // forces 1, 1, 1, 1, 2, 10 N: mean 16/6 = 2.667 N, threshold 5.333 N: one strong contact (10 N).
  const ContactStats s = contact_stats({1, 1, 1, 1, 2, 10}, 4);
  EXPECT_EQ(s.contacts, 6u);
  EXPECT_NEAR(s.mean_force, 16.0 / 6.0, 1e-15);
  EXPECT_EQ(s.strong, 1u);
  EXPECT_NEAR(s.strong_fraction, 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(s.coordination, 3.0, 1e-15);  // 2 x 6 contacts / 4 grains
  // exactly at the threshold is not strong: 1, 1, 4 -> mean 2, threshold 4
  EXPECT_EQ(contact_stats({1, 1, 4}, 3).strong, 0u);
  EXPECT_EQ(contact_stats({}, 0).contacts, 0u);
  EXPECT_EQ(contact_stats({}, 0).strong_fraction, 0.0);
}
