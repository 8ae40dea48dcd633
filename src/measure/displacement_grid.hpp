// SPDX-License-Identifier: GPL-3.0-or-later
// A displacement field on a regular grid in the vertical x-z plane of a quasi-2D test (what a PIV
// analysis of the front face measures, or what is gathered from the DEM particles).
//
// Units and axes: metres; x horizontal to the right as seen by the camera, z vertically up. Node
// (i, j) sits at (x0 + i dx, z0 + j dz); arrays are row-major with j (z) the slow index, j = 0
// the lowest row. u is the horizontal and w the vertical displacement (w < 0: settlement).
#pragma once
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace demcal::measure {

struct DisplacementGrid {
  int nx = 0, nz = 0;
  double x0 = 0, z0 = 0, dx = 0, dz = 0;
  std::vector<double> u, w;
  std::vector<unsigned char> valid;
  std::vector<double> zncc;  // per node, the PIV's correlation coefficient where it came from a PIV (empty: none)
  std::string source;        // where it came from (file, method)
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * nx + i; }
  double x(int i) const { return x0 + i * dx; }
  double z(int j) const { return z0 + j * dz; }
};

// The grid's nodes with an empty field (every node invalid).
DisplacementGrid make_displacement_grid(double x0, double z0, double dx, double dz, int nx, int nz);

// Particle displacements (x_now - x_ref) gathered onto the grid: each node holds the mean over the
// particles (with include[i] true, or all if include is empty) whose reference centre lies in the
// window of width `window` (m) centred on the node, as a PIV subset of that size would see them;
// nodes with fewer than `min_particles` are invalid. Throws InputError on mismatched arrays.
void gather_particle_displacements(DisplacementGrid& g, const std::vector<Vec3>& x_ref, const std::vector<Vec3>& x_now,
                                   const std::vector<char>& include, double window, int min_particles = 1);

// Normalised RMS difference of two fields on the same grid, over nodes valid in both:
// sqrt(mean |d_a - d_b|^2) / max |d_b| (b is the reference). Also returns the node count.
double normalised_rms_difference(const DisplacementGrid& a, const DisplacementGrid& b, int* nodes = nullptr);

}  // namespace demcal::measure
