// SPDX-License-Identifier: GPL-3.0-or-later
// Small-strain fields from a gridded displacement field (measure/displacement_grid.hpp):
//   exx = du/dx, ezz = dw/dz, exz = (du/dz + dw/dx) / 2              (tension positive)
//   volumetric  ev = exx + ezz   (plane strain; < 0 is compaction, > 0 dilation)
//   max shear   gmax = sqrt((exx - ezz)^2 + (2 exz)^2)  (engineering shear, the Mohr circle's diameter)
// Derivatives by central differences on the grid, (f[i+1] - f[i-1]) / (2 dx); one-sided at the
// grid's edge or next to an invalid node; a node with neither neighbour valid along an axis gets
// no strain (invalid).
#pragma once
#include <vector>

#include "measure/displacement_grid.hpp"

namespace demcal::measure {

struct StrainField {
  int nx = 0, nz = 0;
  std::vector<double> exx, ezz, exz, volumetric, max_shear;
  std::vector<unsigned char> valid;
};

StrainField strain_field(const DisplacementGrid& g);

}  // namespace demcal::measure
