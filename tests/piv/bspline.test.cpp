// SPDX-License-Identifier: GPL-3.0-or-later
// B-spline image interpolation: passes through every pixel (both degrees), its gradient is the
// derivative of its value (central differences), and it reproduces a quadratic ramp exactly
// away from the borders (the mirror boundary is not polynomial; its effect decays as |pole|^n,
// 0.43^20 = 5e-8 for the quintic's slower pole at 20 px).
#include <gtest/gtest.h>

#include <cmath>

#include "piv/bspline.hpp"

using namespace demcal::piv;

TEST(BSpline, InterpolatesPixelsGradientIsTheDerivativeAndPolynomialsAreExact) {
  Image im;
  im.width = 40, im.height = 30;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      im.pixels.push_back(
          static_cast<float>(100 + 50 * std::sin(0.7 * x) * std::cos(0.45 * y) + ((x * 7 + y * 3) % 5)));
  Image quad;
  quad.width = 80, quad.height = 60;
  auto q = [](double x, double y) { return 3 + 0.5 * x + 0.25 * y + 0.02 * x * x - 0.01 * x * y + 0.03 * y * y; };
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) quad.pixels.push_back(static_cast<float>(q(x, y)));
  for (int degree : {3, 5}) {
    const BSplineImage s(im, degree), sq(quad, degree);
    double worst_pixel = 0, worst_grad = 0, worst_poly = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) worst_pixel = std::max(worst_pixel, std::fabs(s.value(x, y) - im.at(x, y)));
    for (double y = 3.1; y < 26; y += 1.37)
      for (double x = 3.3; x < 36; x += 1.71) {
        double gx, gy;
        const double v = s.value(x, y, gx, gy);
        EXPECT_DOUBLE_EQ(v, s.value(x, y));  // the value-only path gives the same number
        const double h = 1e-5;
        worst_grad = std::max({worst_grad, std::fabs(gx - (s.value(x + h, y) - s.value(x - h, y)) / (2 * h)),
                               std::fabs(gy - (s.value(x, y + h) - s.value(x, y - h)) / (2 * h))});
      }
    for (double y = 20.2; y < 40; y += 1.37)
      for (double x = 20.3; x < 60; x += 1.71) worst_poly = std::max(worst_poly, std::fabs(sq.value(x, y) - q(x, y)));
    for (int y = 0; y < im.height; ++y)  // the precomputed pixel values and gradients are the spline's
      for (int x = 0; x < im.width; ++x) {
        double gx, gy, hx, hy;
        const double v = s.at_pixel(x, y, gx, gy), w = s.value(x, y, hx, hy);
        EXPECT_NEAR(v, w, 1e-8);  // v is the pixel; the spline meets it to round-off (worst_pixel below)
        EXPECT_NEAR(gx, hx, 1e-9);
        EXPECT_NEAR(gy, hy, 1e-9);
      }
    EXPECT_LT(worst_pixel, 1e-8) << degree;
    EXPECT_LT(worst_grad, 1e-5) << degree;
    EXPECT_LT(worst_poly, 1e-4) << degree;  // float pixels: the ramp itself is rounded to ~1e-6 relative
  }
}

// The AVX2 clone's layout of the quintic taps (two 4-lane halves, piv/bspline.hpp) gives the bits
// of the 8-lane one, value and gradient, inside the image and at its borders (issue 29: every
// clone gives the same PIV bits; tests/core/isa_clones.test.cpp runs the clones themselves).
TEST(BSpline, TheQuinticInTwoHalvesGivesTheEightLanesBits) {
  Image im;
  im.width = 37, im.height = 29;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      im.pixels.push_back(static_cast<float>(90 + 60 * std::sin(0.9 * x + 0.2 * y) * std::cos(0.5 * y) + (x * y) % 7));
  const BSplineImage s(im, 5);
  int checked = 0;
  for (double y = -0.4; y < im.height - 0.6; y += 0.37)
    for (double x = -0.4; x < im.width - 0.6; x += 0.29) {
      double gx8 = 0, gy8 = 0, gx4 = 0, gy4 = 0;
      const double v8 = s.value<false>(x, y, gx8, gy8), v4 = s.value<true>(x, y, gx4, gy4);
      ASSERT_EQ(v8, v4) << "at " << x << ", " << y;
      ASSERT_EQ(gx8, gx4) << "at " << x << ", " << y;
      ASSERT_EQ(gy8, gy4) << "at " << x << ", " << y;
      ASSERT_EQ(s.value<false>(x, y), s.value<true>(x, y)) << "at " << x << ", " << y;
      ++checked;
    }
  EXPECT_GT(checked, 9000);
}
