// SPDX-License-Identifier: GPL-3.0-or-later
// The angle of repose from a side photograph of the lab pile, measured as demcal's silhouette
// estimator measures a simulated pile (measure/angle_of_repose.hpp), so that the calibration
// compares like with like:
//
//   1. the image is read as grey levels and thresholded by Otsu's method (the pile dark on a light
//      background, or `dark_pile = false` for the reverse);
//   2. the floor line (two points on it, px) is turned horizontal by rotating the mask about its
//      first point (a slightly tilted camera), and everything on or below it is removed;
//   3. the largest connected component above the floor is the pile; its top edge is traced column
//      by column (height above the floor in metres, from the scale);
//   4. a least-squares line is fitted to the left and to the right flank over the same height band
//      as the silhouette estimator (band_lo to band_hi of the pile height), on either side of the
//      peak; the angle is the mean of the two flanks, their half-difference the spread.
// The scale is `m_per_px`, or two marked points `scale_points` = [x1, y1, x2, y2] px a known
// `scale_distance` (m) apart. Errors (InputError naming the photo): no scale, no floor line, no
// pile found, a flank shorter than three grain diameters.
#pragma once
#include <string>
#include <vector>

namespace demcal::piv {

struct PilePhotoSpec {
  std::string path;
  double m_per_px = 0.0;             // 0: from scale_points and scale_distance
  std::vector<double> scale_points;  // [x1, y1, x2, y2] px
  double scale_distance = 0.0;       // m between the two scale points
  std::vector<double> floor_line;    // [x1, y1, x2, y2] px: two points on the floor line
  bool dark_pile = true;
  double grain_diameter = 0.0;  // m: a flank must span three of these
  double band_lo = 0.2, band_hi = 0.8;
};

struct PilePhotoAngle {
  double mean_deg = 0.0, left_deg = 0.0, right_deg = 0.0;
  double spread_deg = 0.0;      // |left - right| / 2
  double standard_error = 0.0;  // deg, of the mean of the two flanks: sd / sqrt(2) = |left - right| / 2
  double pile_height_m = 0.0;
  double tilt_deg = 0.0;  // of the floor line in the image
  double left_span_m = 0.0, right_span_m = 0.0;
};

PilePhotoAngle measure_pile_photo(const PilePhotoSpec& spec);

// A synthetic side photograph of a pile (for tests and for trying the photo target on a demcal
// pile): the silhouette of the spheres seen along y (orthographic), dark with a grain texture on a
// light background lit from one side, standing on a dark floor plate, blurred, with sensor noise,
// and the camera turned by tilt_deg. Writes an 8-bit PNG; returns what a user would mark on it.
struct PhotoRender {
  double pixel = 1e-4;  // m per pixel
  double tilt_deg = 0.0;
  double blur_px = 1.2, noise = 6.0;  // Gaussian blur sigma (px); noise sd (grey levels)
  int margin_px = 60, floor_px = 25;
  unsigned seed = 1;
};
struct RenderedPhoto {
  int width = 0, height = 0;
  double m_per_px = 0.0;
  std::vector<double> floor_line;  // [x1, y1, x2, y2] px on the floor line in the written image
};
// The pile: sphere centres (x, z in m, the floor at z = 0, the axis at x = 0) and radii.
RenderedPhoto render_pile_photo(const std::string& path, const std::vector<double>& x, const std::vector<double>& z,
                                const std::vector<double>& radius, const PhotoRender& options);

}  // namespace demcal::piv
