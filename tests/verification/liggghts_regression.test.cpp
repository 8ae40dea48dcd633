// SPDX-License-Identifier: GPL-3.0-or-later
// Algorithm-level regression against LIGGGHTS 3.8 (contact-model.md section 8.6: [run] numbers,
// equal to an independent re-implementation to 12 digits). These exercise the whole chain:
// half-step velocities, spring increment-then-project, Coulomb truncation, lever arms, EPSD2.
#include <gtest/gtest.h>

#include "support/report.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {

// Steps until the first step after contact with overlap <= 0; returns the step count.
template <class Overlap>
long run_through_contact(Simulation& s, Overlap overlap) {
  bool touched = false;
  for (long k = 1; k < 100000; ++k) {
    s.step();
    if (overlap() > 0)
      touched = true;
    else if (touched)
      return k;
  }
  return -1;
}

void expect_rel(double got, double want, double tol = 1e-9) {
  EXPECT_NEAR(got, want, tol * std::fabs(want)) << "want " << want;
}

}  // namespace

TEST(LiggghtsRegression, ObliqueWallImpact) {
  for (auto [mu, vx, wy] :
       {std::tuple{0.4, 0.247267200363, 187.328942418}, std::tuple{0.1, 0.404407762262, 18.7486850216}}) {
    Simulation s = make_sim({0.2, mu, 0.3}, 1e-6);
    s.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, 0));
    s.add_particles({{{0, 0, 1.2001e-3}, 1.2e-3, 0, {0.5, 0, -0.5}}});
    const auto& P = s.world().particles;
    const long end = run_through_contact(s, [&] { return 1.2e-3 - P.x[0].z; });
    EXPECT_EQ(end, 110);
    report("oblique wall impact mu=" + std::to_string(mu).substr(0, 3) + ": v_x vs LIGGGHTS", P.v[0].x, vx, 1e-9);
    report("oblique wall impact mu=" + std::to_string(mu).substr(0, 3) + ": omega_y vs LIGGGHTS", P.omega[0].y, wy,
           1e-9);
    expect_rel(P.v[0].x, vx);
    expect_rel(P.omega[0].y, wy);
    expect_rel(P.v[0].z, 0.0989852838899);
  }
}

TEST(LiggghtsRegression, ObliqueSpinningPairUnequalRadii) {
  Simulation s = make_sim({0.2, 0.4, 0.3}, 1e-6);
  s.add_particles({{{-1.2001e-3, 3e-4, 1e-4}, 1.2e-3, 0, {0.5, 0.2, -0.1}, {10, 50, -80}},
                   {{1.5001e-3, 0, 0}, 1.5e-3, 0, {-0.5, 0, 0}, {0, -30, 20}}});
  const auto& P = s.world().particles;
  // Slots can be permuted by the spatial sort: find the particles by id.
  auto slot = [&](int id) { return P.id[0] == id ? 0 : 1; };
  const long end = run_through_contact(s, [&] { return 2.7e-3 - norm(P.x[1] - P.x[0]); });
  EXPECT_EQ(end, 111);
  const int a = slot(0), b = slot(1);
  const Vec3 v1{-0.271698078434, 0.226333802075, -0.063105111608}, w1{2.15663214039, -16.017461076, -87.7583456021};
  const Vec3 v2{-0.104890583842, -0.0134829066623, -0.0188901828567},
      w2{-2.38355882031, -21.8881729743, -72.1762770286};
  double worst = 0;
  for (int k = 0; k < 3; ++k)
    for (auto [got, want] :
         {std::pair{P.v[a][k], v1[k]}, {P.omega[a][k], w1[k]}, {P.v[b][k], v2[k]}, {P.omega[b][k], w2[k]}})
      worst = std::max(worst, std::fabs(got - want) / std::fabs(want));
  report("oblique spinning unequal pair: worst of 12 components vs LIGGGHTS", worst, 0.0, 1e-9);
  for (int k = 0; k < 3; ++k) {
    expect_rel(P.v[a][k], v1[k]);
    expect_rel(P.omega[a][k], w1[k]);
    expect_rel(P.v[b][k], v2[k]);
    expect_rel(P.omega[b][k], w2[k]);
  }
}
