// SPDX-License-Identifier: GPL-3.0-or-later
// Import of external PIV results onto demcal's DisplacementGrid (measure/displacement_grid.hpp).
//
// Accepted: CSV (a header naming the columns; by default x, y, u, v, optional valid), HDF5 (1-D or
// 2-D datasets of those names) and MATLAB .mat files, v5 and v7.3 (read with matio), e.g.
// GeoPIV-RG results saved from MATLAB: variables x, y, u, v of equal size, as columns or
// meshgrid matrices; other variable names are given in PivImportSpec. Points must lie on a
// regular grid (each distinct x and y value a column and a row, equal spacing); NaN = invalid.
//
// Units and axes (stated in the spec, not guessed): `units` "px" or "mm" or "m"; `y_down` true for
// image coordinates (GeoPIV-RG's, y and v positive downwards), false for z up. Pixels need
// m_per_px and the pixel origin of physical (0, 0). The result is in metres, x right, z up.
#pragma once
#include <string>

#include "measure/displacement_grid.hpp"

namespace demcal::io {

struct PivImportSpec {
  std::string path;
  std::string x = "x", y = "y", u = "u", v = "v", valid;  // column / dataset / variable names
  std::string zncc;          // each subset's ZNCC (empty: not read), to weight a comparison by the PIV's own noise
  std::string units = "px";  // px, mm or m
  bool y_down = true;
  double m_per_px = 1e-3;             // for px
  double origin_x = 0, origin_y = 0;  // in the file's units: where physical (0, 0) is
};

// InputError naming the file and what is wrong (missing variable, sizes, not a grid, units).
measure::DisplacementGrid import_piv_field(const PivImportSpec& spec);

}  // namespace demcal::io
