// SPDX-License-Identifier: GPL-3.0-or-later
// The settled-zone and strain-zone shapes (measure/field_shape.hpp) on fields whose answers are
// known by construction: a vertical band (no widening), a funnel of set slope, a zone with a hole.
#include <gtest/gtest.h>

#include <cmath>

#include "measure/field_shape.hpp"

using namespace demcal::measure;

namespace {

// A 61 x 11 grid at 5 mm (x from -150 mm, z from 0), every node valid, w = -depth inside
// |x| <= half(z) and 0 outside.
DisplacementGrid zone(double depth, double (*half)(double)) {
  DisplacementGrid g = make_displacement_grid(-0.150, 0.0, 0.005, 0.005, 61, 11);
  for (int j = 0; j < g.nz; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = g.index(i, j);
      g.valid[k] = 1;
      g.w[k] = std::fabs(g.x(i)) <= half(g.z(j)) + 1e-9 ? -depth : 0.0;
    }
  return g;
}
double band(double) { return 0.025; }                // 50 mm wide at every height
double funnel(double z) { return 0.025 + 0.5 * z; }  // widens by 1 m per m (both sides 0.5)

}  // namespace

TEST(FieldShape, AVerticalBandIsAsWideAtTheSurfaceAsAtTheGateAndDoesNotWiden) {
  const DisplacementGrid g = zone(0.002, band);
  // nodes at x = -25 ... 25 mm: 11 nodes, span 10 x 5 mm + 5 mm = 55 mm (a node stands for its 5 mm)
  EXPECT_NEAR(row_width(g, surface_row(g), 0.0012), 0.055, 1e-12);
  EXPECT_NEAR(row_width(g, row_nearest(g, 0.025), 0.0012), 0.055, 1e-12);
  EXPECT_NEAR(widening_slope(g, 0.0012), 0.0, 1e-12);
  EXPECT_EQ(surface_row(g), 10);
  EXPECT_NEAR(max_settlement(g), 0.002, 1e-15);
  EXPECT_NEAR(settled_area(g, 0.0012), 11 * 11 * 0.005 * 0.005, 1e-15);
  EXPECT_NEAR(settled_area(g, 0.0025), 0.0, 1e-15);  // shallower than the threshold: nothing settled
}

TEST(FieldShape, AFunnelWidensAtItsSlope) {
  const DisplacementGrid g = zone(0.002, funnel);
  // the half width grows 0.5 per unit height: the node span by 2 x 0.5 = 1 per unit, to the
  // grid's 5 mm steps (each row's span is a multiple of dx); the least squares slope is within
  // one step over the 50 mm height
  EXPECT_NEAR(widening_slope(g, 0.0012), 1.0, 0.005 / 0.050);
  EXPECT_GT(row_width(g, 10, 0.0012), row_width(g, 0, 0.0012) + 0.045);
}

TEST(FieldShape, AZoneWithAHoleIsAsWideAsItsEdgesAndItsExtentCountsItsRows) {
  DisplacementGrid g = zone(0.002, band);
  g.w[g.index(30, 5)] = 0.0;  // the centre node of row 5 not settled
  EXPECT_NEAR(row_width(g, 5, 0.0012), 0.055, 1e-12);
  g.valid[g.index(30, 5)] = 0;
  StrainField s;
  s.nx = g.nx, s.nz = g.nz;
  s.volumetric.assign(g.w.size(), 0.0), s.valid.assign(g.w.size(), 1);
  for (int j = 3; j <= 7; ++j)  // rows 3-7 (25 mm high), x from -10 to 20 mm (7 nodes, 35 mm)
    for (int i = 28; i <= 34; ++i) s.volumetric[g.index(i, j)] = (j % 2 ? -0.02 : 0.015);
  const ZoneExtent e = zone_extent(g, strain_zone(s, 0.01));
  EXPECT_NEAR(e.height, 0.025, 1e-12);
  EXPECT_NEAR(e.width, 0.035, 1e-12);
  EXPECT_NEAR(zone_row_width(g, 9, strain_zone(s, 0.01)), 0.0, 1e-15);
  EXPECT_TRUE(std::isnan(widening_slope(make_displacement_grid(0, 0, 0.005, 0.005, 3, 3), 0.0012)));
}
