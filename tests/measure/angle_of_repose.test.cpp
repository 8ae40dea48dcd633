// SPDX-License-Identifier: GPL-3.0-or-later
// The three angle-of-repose estimators on synthetic cones of known angle: each within 0.5 degrees
// (issue: lifting cylinder, "Measuring the angle of repose").
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "measure/angle_of_repose.hpp"
#include "support/report.hpp"

using namespace demcal;
using namespace demcal::measure;

namespace {

// Spheres of radius r on a simple cubic lattice of spacing 2r (cells [0, 2r], [2r, 4r], ... so
// that the cells tile the cone from the floor up), every centre inside the cone of base radius Rb
// and angle theta whose apex is on the axis x = y = 0, floor at z = 0.
PileParticles cone(double theta_deg, double Rb, double r) {
  PileParticles p;
  const double t = std::tan(theta_deg * M_PI / 180.0), H = Rb * t, a = 2 * r;
  for (double z = r; z < H; z += a)
    for (double x = -Rb + r; x < Rb; x += a)
      for (double y = -Rb + r; y < Rb; y += a)
        if (z < H - std::hypot(x, y) * t) {
          p.x.push_back({x, y, z});
          p.radius.push_back(r);
        }
  return p;
}

}  // namespace

TEST(AngleOfRepose, SyntheticConesGiveTheirAngleBackWithinHalfADegree) {
  for (double theta : {20.0, 29.0, 38.0}) {
    const PileParticles p = cone(theta, 0.05, 0.5e-3);
    AngleOfReposeOptions o;
    const AngleOfRepose a = angle_of_repose(p, o);
    const std::string tag = std::to_string(int(theta)) + " deg cone, ";
    demcal::testing::report(tag + "surface profile (deg)", a.profile.mean_deg, theta, 0.5 / theta);
    demcal::testing::report(tag + "centre-of-mass cone (deg)", a.cone.mean_deg, theta, 0.5 / theta);
    demcal::testing::report(tag + "side silhouette (deg)", a.silhouette.mean_deg, theta, 0.5 / theta);
    EXPECT_NEAR(a.profile.mean_deg, theta, 0.5);
    EXPECT_NEAR(a.cone.mean_deg, theta, 0.5);
    EXPECT_NEAR(a.silhouette.mean_deg, theta, 0.5);
    EXPECT_EQ(a.profile.samples, 8);
    EXPECT_EQ(a.silhouette.samples, 8);
    EXPECT_LT(a.profile.spread_deg, 1.0);
  }
}

TEST(AngleOfRepose, FlatLayerHasNoFlankAndEmptyPileIsAnError) {
  PileParticles layer;
  for (double x = -0.02; x < 0.02; x += 1e-3)
    for (double y = -0.02; y < 0.02; y += 1e-3) {
      layer.x.push_back({x, y, 0.5e-3});
      layer.radius.push_back(0.5e-3);
    }
  const AngleOfRepose a = angle_of_repose(layer, {});
  // No flank: the profile finds nothing to fit; the silhouette's dips between touching spheres
  // (seen along a lattice row) fit as level ground.
  EXPECT_EQ(a.profile.samples, 0);
  if (a.silhouette.samples > 0) {
    EXPECT_LT(std::fabs(a.silhouette.mean_deg), 1.0);
  }
  // Cone estimate: 2 z_c / mean(rho), with the mean distance from the centre of a square of side
  // s = 0.3826 s (= 15.30 mm for s = 40 mm): atan(1 mm / 15.30 mm) = 3.74 deg.
  EXPECT_NEAR(a.cone.mean_deg, std::atan(1.0 / 15.30) * 180 / M_PI, 0.05);
  EXPECT_THROW(angle_of_repose(PileParticles{}, {}), InputError);
}
