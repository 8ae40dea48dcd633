// SPDX-License-Identifier: GPL-3.0-or-later
// Void ratio against closed-form packings: simple cubic (e = 6/pi - 1 = 0.9099) and face-centred
// cubic (e = 3 sqrt(2)/pi - 1 = 0.3505) lattices, measured in boxes that cut spheres at arbitrary
// offsets (tolerance 2e-3 on e), the cut-sphere volume against the spherical cap, and bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "measure/void_ratio.hpp"

using namespace demcal;
using namespace demcal::measure;

namespace {

struct Lattice {
  std::vector<Vec3> x;
  std::vector<double> r;
};

Lattice cubic(double a, int n, bool fcc) {
  Lattice l;
  const double rad = fcc ? a * std::sqrt(2.0) / 4 : a / 2;
  const Vec3 basis_fcc[] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = -1; i <= n; ++i)
    for (int j = -1; j <= n; ++j)
      for (int k = -1; k <= n; ++k)
        for (int b = 0; b < (fcc ? 4 : 1); ++b) {
          const Vec3& o = basis_fcc[b];
          l.x.push_back({(i + o.x) * a, (j + o.y) * a, (k + o.z) * a});
          l.r.push_back(rad);
        }
  return l;
}

}  // namespace

TEST(VoidRatio, SimpleCubicAndFccLatticesGiveTheirClosedForm) {
  const double a = 2e-3;
  for (bool fcc : {false, true}) {
    const Lattice l = cubic(a, 10, fcc);
    const double exact = fcc ? 3 * std::sqrt(2.0) / M_PI - 1 : 6 / M_PI - 1;
    // a box of whole cells (faces cut spheres through their centres) and one at an odd offset
    for (double off : {0.0, 0.37 * a}) {
      const Box3 box{{a + off, a + off, a + off}, {7 * a + off, 7 * a + off, 7 * a + off}};
      const VoidRatio v = void_ratio(l.x, l.r, box);
      EXPECT_NEAR(v.void_ratio, exact, 2e-3) << (fcc ? "fcc" : "sc") << " offset " << off;
      EXPECT_GT(v.cut, 0);
      std::printf("VERIFY | void ratio, %s lattice, box offset %.2f a | %.6f | %.6f | %.3g | %.3g\n",
                  fcc ? "fcc" : "simple cubic", off / a, v.void_ratio, exact, std::fabs(v.void_ratio - exact) / exact,
                  2e-3 / exact);
    }
  }
}

TEST(VoidRatio, CutSphereMatchesTheSphericalCapAndBadInputIsRefused) {
  const double r = 1e-3, h = 0.4e-3;  // a cap of height h = r - d above the plane z = d
  const Box3 above{{-1, -1, r - h}, {1, 1, 1}};
  const double cap = M_PI * h * h * (3 * r - h) / 3;
  EXPECT_NEAR(sphere_volume_in_box({0, 0, 0}, r, above) / cap, 1.0, 2e-3);
  EXPECT_DOUBLE_EQ(sphere_volume_in_box({0, 0, 0}, r, {{-1, -1, -1}, {1, 1, 1}}), 4.0 / 3.0 * M_PI * r * r * r);
  EXPECT_EQ(sphere_volume_in_box({0, 0, 0}, r, {{2e-3, -1, -1}, {1, 1, 1}}), 0.0);
  EXPECT_THROW(void_ratio({{0, 0, 0}}, {r}, {{0, 0, 0}, {0, 1, 1}}), InputError);
  EXPECT_THROW(void_ratio({{0, 0, 0}}, {}, {{-1, -1, -1}, {1, 1, 1}}), InputError);
  EXPECT_THROW(void_ratio({{5, 5, 5}}, {r}, {{-1, -1, -1}, {1, 1, 1}}), InputError);  // no solid
}
