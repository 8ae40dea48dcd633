// SPDX-License-Identifier: GPL-3.0-or-later
// From image pixels to the physical x-z plane: image x right, y down (pixel centres at integer
// coordinates); physical x right, z up, metres. X = (x - origin_x) * m_per_px,
// Z = (origin_y - y) * m_per_px; displacements u = u_px * m_per_px, w = -v_px * m_per_px.
#pragma once
#include "measure/displacement_grid.hpp"
#include "piv/sequence.hpp"

namespace demcal::piv {

struct ImageScale {
  double m_per_px = 1e-3;
  double origin_x = 0, origin_y = 0;  // the pixel at physical (0, 0)
};

// The scale from two marked points a, b (pixels) a known distance apart (metres).
ImageScale scale_from_points(Point2 a, Point2 b, double distance_m, Point2 origin = {});

// A tracked frame on the physical grid (the PIV grid must be regular: it is, by make_grid).
measure::DisplacementGrid to_displacement_grid(const PivField& grid, const FrameResult& frame, const ImageScale& s);

}  // namespace demcal::piv
