// SPDX-License-Identifier: GPL-3.0-or-later
// Pictures (Cairo): line/marker plots with error bars for sweeps and objective traces, and a
// side view of a pile with its fitted flank lines. Axes get "nice" ticks (1, 2, 5 x 10^k); an axis
// whose data are never negative starts at 0 at the lowest; legends sit right of the frame. Every
// write_*_png also writes the same picture as vectors beside it (.pdf, same stem: for papers). Text
// goes through display_text: code names and ASCII stand-ins become words and symbols. Every picture
// is drawn at a journal's double-column width (175 mm: the PDF 496 pt wide, the PNG 1378 px at
// 200 dpi) with its text at 8-9 pt, whatever its canvas size in units (the width and height below
// set its proportions and the room its text has).
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "measure/angle_of_repose.hpp"

namespace demcal::io {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y, yerr;  // yerr empty or one per point (half-length of the bar)
  bool line = true, markers = true;
  int colour = -1;      // palette index (-1: the series' own position)
  bool dashed = false;  // a dashed line (e.g. a confidence band's edges)
};

struct PlotLine {  // a horizontal reference line (a target) or band
  double y;
  std::string label;
  double half_band = 0.0;  // > 0: shaded band y +- half_band
};

struct LinePlot {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  std::vector<PlotLine> hlines;
  int width = 900, height = 600;
  double x_min = NAN, x_max = NAN;  // the x window shown (NaN: the data's); y fits the data inside it
  bool y_from_zero = false;         // the y axis includes 0 (e.g. a misfit)
};

// The normalised time T = t / T_c that sinkhole pictures show by default: where the paper's
// Figs 10, 11 and 16 live (the run itself goes on to T of 30 and more).
inline constexpr double kNormalisedTimeWindow = 1.5;

// What a picture shows for a label: rolling_friction -> "rolling friction μᵣ", "+-" -> "±",
// "(deg)" -> "(°)", D_t -> "Dₜ", ... (the table in plot.cpp).
std::string display_text(const std::string& label);

// The axes a line plot gets: the data's range (inside the x window), padded to "nice" ticks; an
// axis whose values are never negative stops at 0 (error bars below 0 are clipped).
struct PlotFrame {
  double x0, x1, x_step, y0, y1, y_step;
};
PlotFrame line_plot_frame(const LinePlot& plot);

// Throws OutputError (naming the path) if the picture cannot be written.
void write_png(const std::string& path, const LinePlot& plot);
// Small multiples: one panel per plot (each of its own width and height), `columns` per row (at
// most 2: the figure is 175 mm wide); for noisy series that would hide each other in one frame.
void write_panels_png(const std::string& path, const std::vector<LinePlot>& panels, int columns);

// Grouped bars (sensitivity indices): one group per category (a parameter), one bar per series in
// each group, with an optional interval per bar (drawn as a whisker from lo to hi).
struct BarSeries {
  std::string label;
  std::vector<double> value;   // one per category (NaN: no bar)
  std::vector<double> lo, hi;  // empty or one per category
};
struct BarChart {
  std::string title, ylabel;
  std::vector<std::string> categories;
  std::vector<BarSeries> series;
  int width = 900, height = 560;
};
void write_bar_png(const std::string& path, const BarChart& chart);

// A scalar field on a regular x-z grid as a colour map with a colour bar (Fig. 6 / 8 of the
// paper): sequential colours, or a diverging blue-white-red map centred on zero for signed fields.
struct FieldMap {
  int nx = 0, nz = 0;
  double x0 = 0, z0 = 0, dx = 1, dz = 1;  // node (i, j) at (x0 + i dx, z0 + j dz); j = 0 the lowest row
  std::vector<double> values;             // row-major, j slow
  std::vector<unsigned char> valid;       // empty = all valid; invalid nodes are left grey
  std::string title, unit;                // the colour bar's label
  double length_scale = 1e3;              // axis labels in mm for metre coordinates
  std::string axis_unit = "mm";
  bool diverging = false;
  double lo = NAN, hi = NAN;  // colour range; NaN = from the data
};
void write_field_png(const std::string& path, const FieldMap& map);

// Side view of a pile: every particle drawn as a disc (orthographic, viewed along the horizontal
// direction at `view_angle` + 90 degrees, farther grains darker), the flank lines fitted in that
// view (red), a 10 mm scale bar and a caption (the measured angles).
void write_pile_side_png(const std::string& path, const measure::PileParticles& pile, const Vec3& axis_point,
                         double view_angle, const std::vector<measure::FlankLine>& flanks, const std::string& caption);

// Contact-force network in the x-z plane (Fig. 15 of the paper): each particle-particle contact a
// segment between the two centres, its width proportional to the normal force over the mean (at
// most 6 px); strong contacts (force above `strong_factor` x the mean) red, the others grey.
struct NetworkPicture {
  std::vector<double> x1, z1, x2, z2, force;      // m, N
  double x_lo = 0, x_hi = 1, z_lo = 0, z_hi = 1;  // the frame (m)
  std::string title;
  double strong_factor = 2.0;
};
void write_network_png(const std::string& path, const NetworkPicture& p);

}  // namespace demcal::io
