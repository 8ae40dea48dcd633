// SPDX-License-Identifier: GPL-3.0-or-later
// Angle of repose of a conical pile from the final particle positions, by three estimators, so
// that a user can pick the one that matches the lab method (section 3.1 of the paper measures the
// pile of a lifting-cylinder test from a photograph).
//
// 1. Surface profile (`profile`): the pile is split into `sectors` azimuthal sectors around its
//    axis; in each, radial bins of width `bin_width` keep the highest particle top (z + r). A
//    least-squares line z_top = a + b rho (GSL gsl_fit_linear) is fitted over the flank band, the
//    bins whose top lies between `band_lo` and `band_hi` of the pile height above the floor; the
//    sector's angle is atan(-b). Reported: mean and standard deviation over the sectors.
// 2. Centre-of-mass cone (`cone`): for a solid cone of height H and base radius R_b the centre of
//    mass is at H/4 and the mean distance from the axis is R_b/2, so tan(theta) = 2 z_c / mean(rho)
//    (volume-weighted over the particles, z_c above the floor). Exact for a full cone; a pile with a
//    flat top or a long toe reads lower. Cheap and noise-free, good for trends.
// 3. Side silhouette (`silhouette`): the pile is rendered as seen from the side (orthographic, each
//    sphere a disc) at `views` angles around the axis on a pixel grid of `pixel` metres; in each
//    image the top edge of the silhouette is traced column by column and a line is fitted to the
//    left and the right flank over the same height band. Reported: mean and standard deviation
//    over the 2 x views flanks, as an experimenter measuring a photograph would get.
// A flank must span at least three bins (profile) or three mean diameters (silhouette) across.
#pragma once
#include <vector>

#include "core/vec3.hpp"

namespace demcal::measure {

struct PileParticles {
  std::vector<Vec3> x;
  std::vector<double> radius;
};

struct AngleOfReposeOptions {
  Vec3 axis_point{};       // a point on the pile axis (vertical); z is the floor height
  int sectors = 8;         // profile estimator
  double bin_width = 0.0;  // m; 0 = the mean particle diameter
  double band_lo = 0.2;    // flank band, fractions of the pile height
  double band_hi = 0.8;
  int views = 4;       // silhouette estimator: view directions over 180 degrees
  double pixel = 0.0;  // m; 0 = a fifth of the mean particle diameter
};

struct AngleEstimate {
  double mean_deg = 0.0;
  double spread_deg = 0.0;  // standard deviation over sectors / flanks (0 for the cone estimate)
  int samples = 0;          // sectors or flanks that gave a fit
};

// One fitted silhouette flank: z = intercept + slope u over [u_lo, u_hi] (m, u across the image,
// z above the floor) in the view at `view_angle` (radians about the axis).
struct FlankLine {
  double view_angle, u_lo, u_hi, intercept, slope;
};

struct AngleOfRepose {
  AngleEstimate profile, cone, silhouette;
  std::vector<FlankLine> silhouette_flanks;
  double pile_height = 0.0;  // m above the floor (highest particle top)
  double pile_radius = 0.0;  // m, farthest particle edge from the axis
};

// Throws InputError for an empty pile or options out of range.
AngleOfRepose angle_of_repose(const PileParticles& pile, const AngleOfReposeOptions& o);

// Side silhouette image used by the silhouette estimator (row 0 at the top), for pictures:
// width x height pixels, 1 = covered by a particle. `view_angle` is in radians about the axis.
struct Silhouette {
  int width = 0, height = 0;
  double pixel = 0.0, u0 = 0.0, z0 = 0.0;  // pixel size, horizontal and vertical origin (m)
  std::vector<unsigned char> covered;
};
Silhouette render_silhouette(const PileParticles& pile, const Vec3& axis_point, double view_angle, double pixel);

}  // namespace demcal::measure
