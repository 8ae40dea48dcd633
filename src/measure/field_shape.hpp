// SPDX-License-Identifier: GPL-3.0-or-later
// The shape of the settled zone and of the strain zone in a displacement field (the quantities of
// experiments/paper/findings.toml F1-F5, F11, F12). The gate's centre is at x = 0 and its level at
// z = 0; w is vertical displacement, negative downwards, so a node "settled" has -w >= threshold.
//
//   max_settlement          max over valid nodes of -w (m)
//   settled_area            (settled nodes) x dx x dz (m^2)
//   row_width(j)            the span of the settled nodes of row j: rightmost x - leftmost x + dx
//                           (m; 0 without one). The span, not the count: a zone with a hole in it
//                           is as wide as its edges.
//   surface_row             the highest row with at least half of its nodes valid (the surface as a
//                           PIV grid sees it; -1 without one)
//   row_nearest(z)          the row whose height is nearest z
//   widening_slope          least-squares slope of row_width against the row's height over the
//                           rows that hold a settled node (m/m; NaN with fewer than 2 such rows)
//   zone extents            of the nodes where pred holds: height = top - bottom + dz, width = the
//                           widest row span (m; 0 without one)
#pragma once
#include <functional>
#include <vector>

#include "measure/displacement_grid.hpp"
#include "measure/strain.hpp"

namespace demcal::measure {

double max_settlement(const DisplacementGrid& g);
double settled_area(const DisplacementGrid& g, double threshold);
double row_width(const DisplacementGrid& g, int j, double threshold);
int surface_row(const DisplacementGrid& g);
int row_nearest(const DisplacementGrid& g, double z);
double widening_slope(const DisplacementGrid& g, double threshold);

struct ZoneExtent {
  double height = 0.0, width = 0.0;  // m
};
// Nodes of the grid g (same nx, nz as its field) where in_zone(node index) is true.
ZoneExtent zone_extent(const DisplacementGrid& g, const std::function<bool(std::size_t)>& in_zone);
// The span of one row's nodes where in_zone holds (m; 0 without one).
double zone_row_width(const DisplacementGrid& g, int j, const std::function<bool(std::size_t)>& in_zone);
// |volumetric strain| >= level (valid strain nodes only).
std::function<bool(std::size_t)> strain_zone(const StrainField& s, double level);

}  // namespace demcal::measure
