// SPDX-License-Identifier: GPL-3.0-or-later
// Single-contact checks of each law against the derived values of contact-model.md section 8
// (table "Derived quantities", project parameters, R = 1.2 mm).
#include <gtest/gtest.h>

#include <cmath>

#include "contact/contact_law.hpp"
#include "contact/registry.hpp"
#include "core/error.hpp"

using namespace demcal;

namespace {

const Material sand{"sand", 3e8, 0.3, 2650};
constexpr double R = 1.2e-3, m = 1.918131e-5;

void expect_rel(double got, double want, double tol) { EXPECT_NEAR(got, want, tol * std::fabs(want)) << want; }

}  // namespace

TEST(PairLaw, EffectiveModuliAndDampingFactorMatchTheSpec) {
  const PairLaw p = make_pair_law(sand, sand, {0.2, 0.4, 0.3, true});
  expect_rel(p.e_star, 1.648352e8, 1e-6);
  expect_rel(p.g_star, 3.393665e7, 1e-6);
  expect_rel(restitution_beta(0.2), -0.45594981, 1e-7);
  EXPECT_EQ(restitution_beta(1.0), 0.0);
  expect_rel(rayleigh_time(sand, R), 1.952044e-5, 1e-6);
}

TEST(HertzNormal, StiffnessAndDampingAtTenMicrometres) {
  // pp at delta = 1e-5 m: k_n = 1.70241e4 N/m, gamma_n = 0.411963 N s/m.
  const PairLaw p = make_pair_law(sand, sand, {0.2, 0.4, 0.3, true});
  ContactGeometry g = pair_geometry({0, 0, 1}, 1e-5, R / 2, m / 2, R, R, {}, {}, {}, {});
  const NormalForce f0 = hertz_normal(g, p);
  const double k_n = f0.force / 1e-5;
  expect_rel(k_n, 1.70241e4, 1e-5);
  g.v_n = -0.1;  // approaching: damping adds repulsion gamma_n * 0.1
  expect_rel((hertz_normal(g, p).force - f0.force) / 0.1, 0.411963, 1e-5);
}

TEST(MindlinTangential, StiffnessDampingAndCoulombTruncation) {
  const PairLaw p = make_pair_law(sand, sand, {0.2, 0.4, 0.3, true});
  ContactGeometry g = pair_geometry({0, 0, 1}, 1e-5, R / 2, m / 2, R, R, {}, {}, {}, {});
  const NormalForce nf = hertz_normal(g, p);
  // A small stored spring along x: elastic F_t = -k_t xi with k_t = 2.10298e4 N/m.
  Vec3 xi{1e-8, 0, 0};
  TangentialForce t = mindlin_tangential(g, p, nf, 1e-6, xi);
  expect_rel(-t.force.x / 1e-8, 2.10298e4, 1e-5);
  // Sticking with v_tr: extra -gamma_t v_tr, gamma_t = 0.373850 N s/m.
  g.v_tr = {0, 1e-3, 0};
  Vec3 xi2{1e-8, 0, 0};
  t = mindlin_tangential(g, p, nf, 0.0, xi2);
  expect_rel(-t.force.y / 1e-3, 0.373850, 1e-5);
  // Sliding: |F_t| = mu F_n exactly, spring cut to mu F_n / k_t, direction kept, no damping.
  Vec3 big{1e-4, 2e-4, 0};
  t = mindlin_tangential(g, p, nf, 0.0, big);
  expect_rel(norm(t.force), 0.4 * nf.force, 1e-12);
  expect_rel(norm(big), 0.4 * nf.force / t.stiffness, 1e-12);
  EXPECT_NEAR(big.y / big.x, 2.0, 1e-12);
  // The spring is projected onto the tangent plane after the increment.
  Vec3 tilted{1e-9, 0, 5e-9};
  mindlin_tangential(g, p, nf, 0.0, tilted);
  EXPECT_EQ(tilted.z, 0.0);
}

TEST(Epsd2Rolling, StiffnessIsKtRstarSquaredAndTorqueIsCapped) {
  const PairLaw p = make_pair_law(sand, sand, {0.2, 0.4, 0.3, true});
  ContactGeometry g = wall_geometry({0, 0, 1}, 8.484873e-8, R, m, {}, {0, 1e-3, 0}, {});
  const NormalForce nf = hertz_normal(g, p);
  const double k_t = 8.0 * p.g_star * nf.contact_radius;
  Vec3 M{};
  const double dt = 1e-6;
  const Vec3 out = epsd2_rolling(g, p, nf.force, k_t, dt, M);
  // Wall contact at the static overlap: k_r = 3.94489e-3 N m/rad (contact-model.md 8).
  const double k_r = out.y / (g.omega_rel.y * dt);
  expect_rel(k_r, 3.94489e-3, 1e-5);
  // Twist (spin about n) is removed.
  ContactGeometry twist = g;
  twist.omega_rel = {0, 0, 5.0};
  Vec3 M2{};
  EXPECT_EQ(norm(epsd2_rolling(twist, p, nf.force, k_t, dt, M2)), 0.0);
  // Cap mu_r R* |F_n| = 6.77407e-8 N m for the sphere resting on the wall.
  Vec3 M3{1.0, 0, 0};
  const Vec3 capped = epsd2_rolling(g, p, nf.force, k_t, dt, M3);
  expect_rel(norm(capped), 6.77407e-8, 1e-5);
}

TEST(ContactRegistry, KnowsTheCoreModelAndNamesTheOthersInErrors) {
  EXPECT_EQ(find_contact_model("hertz_mindlin_epsd2").name, "hertz_mindlin_epsd2");
  try {
    find_contact_model("hooke");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hertz_mindlin_epsd2"), std::string::npos);
  }
}
