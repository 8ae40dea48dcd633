// PNG pictures (Cairo): line/marker plots with error bars for sweeps and objective traces, and a
// side view of a pile with its fitted flank lines. Axes get "nice" ticks (1, 2, 5 x 10^k).
#pragma once
#include <string>
#include <vector>

#include "measure/angle_of_repose.hpp"

namespace demcal::io {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y, yerr;  // yerr empty or one per point (half-length of the bar)
  bool line = true, markers = true;
};

struct PlotLine {                   // a horizontal reference line (a target) or band
  double y;
  std::string label;
  double half_band = 0.0;           // > 0: shaded band y +- half_band
};

struct LinePlot {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  std::vector<PlotLine> hlines;
  int width = 900, height = 600;
};

// Throws IoError (naming the path) if the PNG cannot be written.
void write_png(const std::string& path, const LinePlot& plot);

// Side view of a pile: every particle drawn as a disc (orthographic, viewed along the horizontal
// direction at `view_angle` + 90 degrees, farther grains darker), the flank lines fitted in that
// view (red), a 10 mm scale bar and a caption (the measured angles).
void write_pile_side_png(const std::string& path, const measure::PileParticles& pile, const Vec3& axis_point,
                         double view_angle, const std::vector<measure::FlankLine>& flanks, const std::string& caption);

}  // namespace demcal::io
