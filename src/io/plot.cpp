// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/plot.hpp"

#include <cairo-pdf.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/replaced_file.hpp"

namespace demcal::io {

namespace {

struct Rgb {
  double r, g, b;
};
const Rgb kPalette[] = {{0.12, 0.47, 0.71}, {0.85, 0.37, 0.01}, {0.17, 0.63, 0.17},
                        {0.84, 0.15, 0.16}, {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}};

double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string tick_label(double v, double step) {
  char buf[32];
  const int digits = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  std::snprintf(buf, sizeof buf, "%.*f", digits, std::fabs(v) < 1e-12 * step ? 0.0 : v);
  return buf;
}

}  // namespace

std::string display_text(const std::string& in) {
  // Order matters: the bare names first (a replaced code name must not be replaced again).
  static const std::vector<std::pair<std::regex, std::string>> rules = {
      {std::regex("^friction$"), "sliding friction \u03bc\u209b"},
      {std::regex("against friction$"), "against sliding friction \u03bc\u209b"},
      {std::regex("\\bprep_rolling_friction\\b"), "preparation rolling friction"},
      {std::regex("\\bprep_friction\\b"), "preparation sliding friction"},
      {std::regex("\\bwall_rolling_friction\\b"), "wall rolling friction"},
      {std::regex("\\bwall_friction\\b"), "wall sliding friction"},
      {std::regex("\\brolling_friction\\b"), "rolling friction \u03bc\u1d63"},
      {std::regex("\\baor_silhouette_deg\\b"), "silhouette angle (deg)"},
      {std::regex("\\baor_profile_deg\\b"), "profile angle (deg)"},
      {std::regex("\\baor_cone_deg\\b"), "cone angle (deg)"},
      {std::regex("\\bvoid_ratio\\b"), "void ratio e"},
      {std::regex("\\byoungs_modulus\\b"), "Young's modulus E"},
      {std::regex("\\bpoisson_ratio\\b"), "Poisson's ratio \u03bd"},
      {std::regex("\\bfill_solid_fraction\\b"), "fill solid fraction"},
      {std::regex("^restitution$"), "restitution coefficient"},
      {std::regex("\\bcritical_time_s\\b"), "critical time T_c (s)"},
      {std::regex("\\bmu_r\\b"), "\u03bc\u1d63"},
      {std::regex("\\bmu_s\\b"), "\u03bc\u209b"},
      {std::regex("\\bmu\\*"), "\u03bc*"},
      {std::regex("\\bsigma\\b"), "\u03c3"},
      {std::regex("\\bgamma\\b"), "\u03b3"},
      {std::regex("\\+-"), "\u00b1"},
      {std::regex("\\bdeg\\^2\\b"), "deg\u00b2"},
      {std::regex("\\(deg\\)"), "(\u00b0)"},
      {std::regex("\\(deg, "), "(\u00b0, "},
      {std::regex("([0-9]) deg\\b"), "$1\u00b0"},
      {std::regex("\\bD_t\\b"), "D\u209c"},
      {std::regex("\\bF_n\\b"), "F\u2099"},
      {std::regex("([0-9]) x "), "$1 \u00d7 "},
      {std::regex("\\bR\\^2\\b"), "R\u00b2"},
      {std::regex(" \\^ "), "^"},
  };
  std::string s = in;
  for (const auto& [re, to] : rules) s = std::regex_replace(s, re, to);
  return s;
}

namespace {

// Every picture is drawn at a journal's double-column width, kFigureWidthMm, with its text at 8-9 pt
// (issue 30 item 13): a canvas of W units prints kFigureWidthMm wide (the PDF in points, the PNG at
// kPngDpi), so a point is W / kFigureWidthPt units. Text sizes below are in points; the line plots'
// margins, offsets, markers and line widths were laid out for 14-unit text on a 900-unit canvas and
// are scaled by u() so that they keep their proportion to the text on any canvas (a row of panels).
constexpr double kFigureWidthMm = 175.0, kFigureWidthPt = kFigureWidthMm / 25.4 * 72.0, kPngDpi = 200.0;
thread_local double g_units_per_pt = 900.0 / kFigureWidthPt;

double u(double v) { return v * 8.0 * g_units_per_pt / 14.0; }

void set_font_pt(cairo_t* cr, double pt) { cairo_set_font_size(cr, pt * g_units_per_pt); }

void text(cairo_t* cr, double x, double y, const std::string& raw, double size_pt, double align_x = 0.0,
          double align_y = 0.0, bool vertical = false) {
  const std::string s = display_text(raw);
  set_font_pt(cr, size_pt);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  if (vertical) cairo_rotate(cr, -M_PI / 2);
  cairo_move_to(cr, -align_x * e.width - e.x_bearing, -align_y * e.height - e.y_bearing);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

// The width of a text as drawn (display_text applied) at the current font size.
double text_width(cairo_t* cr, const std::string& raw) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, display_text(raw).c_str(), &e);
  return e.x_advance;
}

// A label split at spaces into lines no wider than max_width as drawn (a word wider than that
// keeps a line of its own); an empty label gives no line.
std::vector<std::string> wrap_words(cairo_t* cr, const std::string& label, double max_width) {
  std::vector<std::string> lines;
  std::istringstream words(label);
  std::string word, line;
  while (words >> word) {
    const std::string longer = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_width(cr, longer) > max_width)
      lines.push_back(line), line = word;
    else
      line = longer;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// wrap_words for a canvas not made yet: `label` at `pt` on a canvas `canvas_width` units wide.
std::vector<std::string> wrapped_at(const std::string& label, double pt, int canvas_width, double max_width) {
  cairo_surface_t* scratch = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1);
  cairo_t* cr = cairo_create(scratch);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, pt * canvas_width / kFigureWidthPt);
  std::vector<std::string> lines = wrap_words(cr, label, max_width);
  cairo_destroy(cr);
  cairo_surface_destroy(scratch);
  return lines;
}

// A white picture with the text font chosen: drawn on a recording surface, which save() then plays
// into the PNG and, beside it, the same picture as vectors (.pdf: the text stays text).
cairo_t* white_canvas(int width, int height, cairo_surface_t*& surf) {
  g_units_per_pt = width / kFigureWidthPt;
  const cairo_rectangle_t extents = {0, 0, static_cast<double>(width), static_cast<double>(height)};
  surf = cairo_recording_surface_create(CAIRO_CONTENT_COLOR, &extents);
  cairo_t* cr = cairo_create(surf);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  return cr;
}

// Horizontal grid lines with their tick labels left of the frame, from y0 to y1 every ys.
template <class F>
void y_grid(cairo_t* cr, double y0, double y1, double ys, double L, double R, F&& Y) {
  cairo_set_line_width(cr, u(1));
  for (double v = y0; v <= y1 + 1e-9 * ys; v += ys) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, L, Y(v)), cairo_line_to(cr, R, Y(v)), cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, L - u(8), Y(v), tick_label(v, ys), 8, 1.0, 0.5);
  }
}

// Plays a recording into `target` (a vector surface is finished: written out); the status of the whole.
cairo_status_t play(cairo_surface_t* recording, cairo_surface_t* target, double scale, bool finish) {
  cairo_t* cr = cairo_create(target);
  cairo_scale(cr, scale, scale);
  cairo_set_source_surface(cr, recording, 0, 0);
  cairo_paint(cr);
  cairo_status_t st = cairo_status(cr);
  cairo_destroy(cr);
  if (finish) cairo_surface_finish(target);
  if (st == CAIRO_STATUS_SUCCESS) st = cairo_surface_status(target);
  return st;
}

std::string with_extension(const std::string& path, const std::string& ext) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + ext;
  return path.substr(0, dot) + ext;
}

// Cairo's stream callback: the bytes are collected in memory, then written with checked calls.
cairo_status_t append_bytes(void* out, const unsigned char* data, unsigned int n) {
  static_cast<std::string*>(out)->append(reinterpret_cast<const char*>(data), n);
  return CAIRO_STATUS_SUCCESS;
}

// The PNG at `path`, and the same picture as a PDF beside it (path with .pdf). Each is drawn into
// memory and then replaces its file whole (io/replaced_file): a full disk leaves the last good
// picture as it was and is an OutputError naming the file.
void save(cairo_surface_t* surf, const std::string& path) {
  cairo_rectangle_t e{};
  cairo_recording_surface_get_extents(surf, &e);
  // the PNG a whole number of pixels wide (1378 at 200 dpi), and no taller than the canvas: a pixel
  // row only partly inside it would come out grey
  const double pt_per_unit = kFigureWidthPt / e.width;
  const int w = static_cast<int>(std::lround(kFigureWidthPt / 72.0 * kPngDpi));
  const double px_per_unit = w / e.width;
  const int h = static_cast<int>(std::floor(e.height * px_per_unit + 1e-6));
  std::string png_bytes, pdf_bytes;
  cairo_surface_t* png = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
  cairo_status_t st = play(surf, png, px_per_unit, false);
  if (st == CAIRO_STATUS_SUCCESS) st = cairo_surface_write_to_png_stream(png, append_bytes, &png_bytes);
  cairo_surface_destroy(png);
  const std::string vpath = with_extension(path, ".pdf");
  std::string failed = st == CAIRO_STATUS_SUCCESS ? "" : path;
  if (failed.empty()) {
    cairo_surface_t* v =
        cairo_pdf_surface_create_for_stream(append_bytes, &pdf_bytes, kFigureWidthPt, e.height * pt_per_unit);
    st = play(surf, v, pt_per_unit, true);
    cairo_surface_destroy(v);
    if (st != CAIRO_STATUS_SUCCESS) failed = vpath;
  }
  cairo_surface_destroy(surf);
  if (!failed.empty()) throw OutputError("cannot draw the picture " + failed + ": " + cairo_status_to_string(st));
  replace_file(path, png_bytes, "picture");
  replace_file(vpath, pdf_bytes, "picture");
}

}  // namespace

PlotFrame line_plot_frame(const LinePlot& p) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  bool values_nonnegative = true;  // judged on the values, not on their error bars
  const auto in_window = [&](double x) {
    return !(std::isfinite(p.x_min) && x < p.x_min) && !(std::isfinite(p.x_max) && x > p.x_max);
  };
  for (const auto& s : p.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !in_window(s.x[i])) continue;
      const double e = i < s.yerr.size() ? s.yerr[i] : 0.0;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i] - e);
      y1 = std::max(y1, s.y[i] + e);
      values_nonnegative = values_nonnegative && s.y[i] >= 0;
    }
  for (const auto& h : p.hlines) {
    y0 = std::min(y0, h.y - h.half_band);
    y1 = std::max(y1, h.y + h.half_band);
    values_nonnegative = values_nonnegative && h.y >= 0;
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
  if (p.y_from_zero) y0 = std::min(y0, 0.0), y1 = std::max(y1, 0.0);
  const bool x_nonnegative = x0 >= 0;
  if (std::isfinite(p.x_min)) x0 = p.x_min;
  if (std::isfinite(p.x_max)) x1 = p.x_max;
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  PlotFrame f;
  f.x_step = nice_step(x1 - x0, 6), f.y_step = nice_step(y1 - y0, 6);
  if (!std::isfinite(p.x_min) && !std::isfinite(p.x_max)) {
    const double xpad = 0.04 * (x1 - x0);  // markers at the ends stay inside the frame
    x0 -= xpad, x1 += xpad;
  }
  y0 = std::floor(y0 / f.y_step - 0.25) * f.y_step, y1 = std::ceil(y1 / f.y_step + 0.25) * f.y_step;
  // a quantity that is never negative (a misfit, a lost mass, z / D_t) gets no negative axis
  if (x_nonnegative) x0 = std::max(x0, 0.0);
  if (values_nonnegative) y0 = std::max(y0, 0.0);
  f.x0 = x0, f.x1 = x1, f.y0 = y0, f.y1 = y1;
  return f;
}

namespace {

// One line plot in the rectangle (0, 0)-(p.width, p.height) of cr's current frame.
// A legend entry drawn as its series is: a line (dashed where the series is), a marker where it
// has markers, an error bar where it has bars.
void legend_symbol(cairo_t* cr, const PlotSeries& s, const Rgb& c, double x, double y) {
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
  if (s.line) {
    cairo_set_line_width(cr, u(2));
    const double dash[] = {u(4), u(3)};
    cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
    cairo_move_to(cr, x, y), cairo_line_to(cr, x + u(18), y), cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  if (!s.yerr.empty()) {
    cairo_set_line_width(cr, u(1.5));
    cairo_move_to(cr, x + u(9), y - u(6)), cairo_line_to(cr, x + u(9), y + u(6));
    cairo_move_to(cr, x + u(6), y - u(6)), cairo_line_to(cr, x + u(12), y - u(6));
    cairo_move_to(cr, x + u(6), y + u(6)), cairo_line_to(cr, x + u(12), y + u(6));
    cairo_stroke(cr);
  }
  if (s.markers || !s.line) {
    cairo_arc(cr, x + u(9), y, u(4.5), 0, 2 * M_PI);
    cairo_fill(cr);
  }
}

// The frame of a line plot in the picture: the data ranges, their tick steps and the pixels they
// map to.
struct LineFrame {
  double x0, x1, xs, y0, y1, ys, L, R, T, B;
  double X(double v) const { return L + (v - x0) / (x1 - x0) * (R - L); }
  double Y(double v) const { return B - (v - y0) / (y1 - y0) * (B - T); }
};

// The legend's lines per series and per line across (a label wider than its column, at most 0.45
// of the picture, wrapped at spaces) and its width.
struct LegendText {
  std::vector<std::vector<std::string>> series, hlines;
  double width = 0;
};
LegendText legend_text(cairo_t* cr, const LinePlot& p) {
  LegendText t;
  set_font_pt(cr, 8);
  const double max_text = 0.45 * p.width - u(50);
  const auto wrap = [&](const std::string& label) {
    std::vector<std::string> lines = wrap_words(cr, label, max_text);
    for (const auto& l : lines) t.width = std::max(t.width, text_width(cr, l) + u(50));
    return lines;
  };
  for (const auto& s : p.series) t.series.push_back(wrap(s.label));
  for (const auto& h : p.hlines) t.hlines.push_back(wrap(h.label));
  t.width = std::min(t.width, 0.45 * p.width);
  return t;
}

// Grid, ticks, frame, title and axis labels.
void draw_line_axes(cairo_t* cr, const LinePlot& p, const LineFrame& f) {
  const double L = f.L, R = f.R, T = f.T, B = f.B;
  auto X = [&](double v) { return f.X(v); };
  auto Y = [&](double v) { return f.Y(v); };
  cairo_set_line_width(cr, u(1));
  for (double v = std::ceil(f.x0 / f.xs - 1e-9) * f.xs; v <= f.x1 + 1e-9 * f.xs; v += f.xs) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, X(v), T), cairo_line_to(cr, X(v), B), cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, X(v), B + u(8), tick_label(v, f.xs), 8, 0.5, 0.0);
  }
  y_grid(cr, f.y0, f.y1, f.ys, L, R, Y);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, L, T, R - L, B - T);
  cairo_stroke(cr);
  text(cr, 0.5 * (L + R), u(15), p.title, 9, 0.5, 0.0);
  text(cr, 0.5 * (L + R), p.height - u(30), p.xlabel, 8.5, 0.5, 0.0);
  text(cr, u(22), 0.5 * (T + B), p.ylabel, 8.5, 0.5, 0.0, true);
}

// The horizontal lines (a target, with its shaded band).
void draw_hlines(cairo_t* cr, const LinePlot& p, const LineFrame& f) {
  const double L = f.L, R = f.R;
  auto Y = [&](double v) { return f.Y(v); };
  for (const auto& h : p.hlines) {
    if (h.half_band > 0) {
      cairo_set_source_rgba(cr, 0.2, 0.6, 0.2, 0.15);
      cairo_rectangle(cr, L, Y(h.y + h.half_band), R - L, Y(h.y - h.half_band) - Y(h.y + h.half_band));
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0.2, 0.5, 0.2);
    const double dash[] = {u(8), u(5)};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_line_width(cr, u(1.5));
    cairo_move_to(cr, L, Y(h.y)), cairo_line_to(cr, R, Y(h.y)), cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
}

// Each series: its line (broken at non-finite values), its error bars and markers.
void draw_series(cairo_t* cr, const LinePlot& p, const LineFrame& f) {
  auto X = [&](double v) { return f.X(v); };
  auto Y = [&](double v) { return f.Y(v); };
  for (std::size_t k = 0; k < p.series.size(); ++k) {
    const auto& s = p.series[k];
    const Rgb c = kPalette[(s.colour >= 0 ? static_cast<std::size_t>(s.colour) : k) % 6];
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, u(2));
    const double dash[] = {u(6), u(4)};
    cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
    if (s.line) {
      bool started = false;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.y[i])) {
          started = false;
          continue;
        }
        if (started)
          cairo_line_to(cr, X(s.x[i]), Y(s.y[i]));
        else
          cairo_move_to(cr, X(s.x[i]), Y(s.y[i]));
        started = true;
      }
      cairo_stroke(cr);
    }
    cairo_set_dash(cr, nullptr, 0, 0);  // bars and markers solid
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      if (i < s.yerr.size() && s.yerr[i] > 0) {
        const double a = Y(s.y[i] - s.yerr[i]), b = Y(s.y[i] + s.yerr[i]);
        cairo_set_line_width(cr, u(1.5));
        cairo_move_to(cr, X(s.x[i]), a), cairo_line_to(cr, X(s.x[i]), b);
        cairo_move_to(cr, X(s.x[i]) - u(5), a), cairo_line_to(cr, X(s.x[i]) + u(5), a);
        cairo_move_to(cr, X(s.x[i]) - u(5), b), cairo_line_to(cr, X(s.x[i]) + u(5), b);
        cairo_stroke(cr);
      }
      if (s.markers) {
        cairo_arc(cr, X(s.x[i]), Y(s.y[i]), u(4.5), 0, 2 * M_PI);
        cairo_fill(cr);
      }
    }
  }
}

// The legend right of the frame: each series as it is drawn, then each line across.
void draw_line_legend(cairo_t* cr, const LinePlot& p, const LineFrame& f, const LegendText& t) {
  const double R = f.R, T = f.T;
  const auto& series_lines = t.series;
  const auto& hline_lines = t.hlines;
  const double lx = R + u(14);
  double ly = T + u(12);
  for (std::size_t k = 0; k < p.series.size(); ++k) {
    if (p.series[k].label.empty()) continue;
    const Rgb c = kPalette[(p.series[k].colour >= 0 ? static_cast<std::size_t>(p.series[k].colour) : k) % 6];
    legend_symbol(cr, p.series[k], c, lx, ly);
    cairo_set_source_rgb(cr, 0, 0, 0);
    for (const auto& line : series_lines[k]) text(cr, lx + u(24), ly, line, 8, 0.0, 0.5), ly += u(18);
    ly += u(2);
  }
  for (std::size_t k = 0; k < p.hlines.size(); ++k) {
    if (p.hlines[k].label.empty()) continue;
    if (p.hlines[k].half_band > 0) {  // the band as it is drawn: shaded, its line dashed through it
      cairo_set_source_rgba(cr, 0.2, 0.6, 0.2, 0.15);
      cairo_rectangle(cr, lx, ly - u(6), u(18), u(12));
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0.2, 0.5, 0.2);
    const double dash[] = {u(4), u(3)};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_line_width(cr, u(1.5));
    cairo_move_to(cr, lx, ly), cairo_line_to(cr, lx + u(18), ly), cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_set_source_rgb(cr, 0, 0, 0);
    for (const auto& line : hline_lines[k]) text(cr, lx + u(24), ly, line, 8, 0.0, 0.5), ly += u(18);
    ly += u(2);
  }
}

void draw_line_plot(cairo_t* cr, const LinePlot& p) {
  const PlotFrame fr = line_plot_frame(p);
  // the legend goes right of the frame, never over the data
  const LegendText legend = legend_text(cr, p);
  const LineFrame f{fr.x0,     fr.x1,
                    fr.x_step, fr.y0,
                    fr.y1,     fr.y_step,
                    u(90),     p.width - u(30) - legend.width,
                    u(50),     static_cast<double>(p.height) - u(70)};
  draw_line_axes(cr, p, f);
  cairo_save(cr);
  cairo_rectangle(cr, f.L, f.T, f.R - f.L, f.B - f.T);
  cairo_clip(cr);
  draw_hlines(cr, p, f);
  draw_series(cr, p, f);
  cairo_restore(cr);
  draw_line_legend(cr, p, f, legend);
}

}  // namespace

void write_png(const std::string& path, const LinePlot& p) {
  cairo_surface_t* surf = nullptr;
  cairo_t* cr = white_canvas(p.width, p.height, surf);
  draw_line_plot(cr, p);
  cairo_destroy(cr);
  save(surf, path);
}

void write_panels_png(const std::string& path, const std::vector<LinePlot>& panels, int columns) {
  if (panels.empty()) throw InputError("write_panels_png: no panel for " + path);
  // at most two across: at the figure's 175 mm, 8 pt text leaves three panels no room to plot in
  columns = std::max(1, std::min<int>({columns, 2, static_cast<int>(panels.size())}));
  const int rows = (static_cast<int>(panels.size()) + columns - 1) / columns;
  int w = 0, h = 0;
  for (const auto& p : panels) w = std::max(w, p.width), h = std::max(h, p.height);
  cairo_surface_t* surf = nullptr;
  cairo_t* cr = white_canvas(columns * w, rows * h, surf);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    cairo_save(cr);
    cairo_translate(cr, static_cast<double>(k % columns) * w, static_cast<double>(k / columns) * h);
    draw_line_plot(cr, panels[k]);
    cairo_restore(cr);
  }
  cairo_destroy(cr);
  save(surf, path);
}

void write_bar_png(const std::string& path, const BarChart& p) {
  if (p.categories.empty()) throw InputError("bar chart " + path + ": no categories");
  double y0 = 0, y1 = 0;
  for (const auto& s : p.series)
    for (std::size_t i = 0; i < s.value.size(); ++i) {
      for (double v : {s.value[i], i < s.lo.size() ? s.lo[i] : NAN, i < s.hi.size() ? s.hi[i] : NAN})
        if (std::isfinite(v)) y0 = std::min(y0, v), y1 = std::max(y1, v);
    }
  if (y1 - y0 < 1e-12) y1 = y0 + 1;
  const double ys = nice_step(y1 - y0, 6);
  y0 = y0 < 0 ? std::floor(y0 / ys - 0.15) * ys : 0.0, y1 = y1 > 0 ? std::ceil(y1 / ys + 0.15) * ys : 0.0;

  cairo_surface_t* surf = nullptr;
  cairo_t* cr = white_canvas(p.width, p.height, surf);
  const double L = 90, R = p.width - 30, T = 50, B = p.height - 70;
  auto Y = [&](double v) { return B - (v - y0) / (y1 - y0) * (B - T); };
  cairo_set_line_width(cr, 1);
  y_grid(cr, y0, y1, ys, L, R, Y);
  const double gw = (R - L) / static_cast<double>(p.categories.size());
  const double bw = 0.8 * gw / static_cast<double>(std::max<std::size_t>(1, p.series.size()));
  for (std::size_t c = 0; c < p.categories.size(); ++c) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, L + (c + 0.5) * gw, B + 8, p.categories[c], 8.5, 0.5, 0.0);
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      const auto& s = p.series[k];
      if (c >= s.value.size() || !std::isfinite(s.value[c])) continue;
      const Rgb col = kPalette[k % 6];
      const double x = L + c * gw + 0.1 * gw + k * bw;
      cairo_set_source_rgb(cr, col.r, col.g, col.b);
      const double a = Y(std::max(0.0, s.value[c])), b = Y(std::min(0.0, s.value[c]));
      cairo_rectangle(cr, x + 0.08 * bw, a, 0.84 * bw, std::max(1.0, b - a));
      cairo_fill(cr);
      if (c < s.lo.size() && c < s.hi.size() && std::isfinite(s.lo[c]) && std::isfinite(s.hi[c])) {
        const double xm = x + 0.5 * bw;
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, 1.5);
        cairo_move_to(cr, xm, Y(s.lo[c])), cairo_line_to(cr, xm, Y(s.hi[c]));
        cairo_move_to(cr, xm - 5, Y(s.lo[c])), cairo_line_to(cr, xm + 5, Y(s.lo[c]));
        cairo_move_to(cr, xm - 5, Y(s.hi[c])), cairo_line_to(cr, xm + 5, Y(s.hi[c]));
        cairo_stroke(cr);
      }
    }
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_move_to(cr, L, Y(0)), cairo_line_to(cr, R, Y(0)), cairo_stroke(cr);
  cairo_rectangle(cr, L, T, R - L, B - T);
  cairo_stroke(cr);
  text(cr, 0.5 * (L + R), 15, p.title, 9, 0.5, 0.0);
  text(cr, 22, 0.5 * (T + B), p.ylabel, 8.5, 0.5, 0.0, true);
  double ly = T + 12;
  for (std::size_t k = 0; k < p.series.size(); ++k) {
    const Rgb col = kPalette[k % 6];
    cairo_set_source_rgb(cr, col.r, col.g, col.b);
    cairo_rectangle(cr, R - 260, ly - 5, 18, 10);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, R - 236, ly, p.series[k].label, 8, 0.0, 0.5);
    ly += 20;
  }
  cairo_destroy(cr);
  save(surf, path);
}

void write_pile_side_png(const std::string& path, const measure::PileParticles& pile, const Vec3& c, double view_angle,
                         const std::vector<measure::FlankLine>& flanks, const std::string& caption) {
  if (pile.x.empty()) throw InputError("pile picture " + path + ": no particles");
  const double cu = std::cos(view_angle), su = std::sin(view_angle);
  struct Disc {
    double u, z, r, depth;
  };
  std::vector<Disc> d;
  double umax = 0, zmax = 0, dmin = INFINITY, dmax = -INFINITY;
  for (std::size_t i = 0; i < pile.x.size(); ++i) {
    const double dx = pile.x[i].x - c.x, dy = pile.x[i].y - c.y;
    Disc q{dx * cu + dy * su, pile.x[i].z - c.z, pile.radius[i], -dx * su + dy * cu};
    umax = std::max(umax, std::fabs(q.u) + q.r);
    zmax = std::max(zmax, q.z + q.r);
    dmin = std::min(dmin, q.depth), dmax = std::max(dmax, q.depth);
    d.push_back(q);
  }
  std::sort(d.begin(), d.end(), [](const Disc& a, const Disc& b) { return a.depth > b.depth; });  // far first
  const int margin = 40;
  const double scale = 820.0 / (2 * umax);  // units per metre: the picture about 900 units wide
  const int W = static_cast<int>(2 * umax * scale) + 2 * margin;
  // the caption wrapped to the picture's width at its 8.5 pt, one line under the other above the pile
  const std::vector<std::string> lines = wrapped_at(caption, 8.5, W, W - 2.0 * margin);
  const double line_h = 1.3 * 8.5 * W / kFigureWidthPt;
  const int caption_h = static_cast<int>(std::ceil(line_h * static_cast<double>(lines.size()))) + 16;
  const int H = static_cast<int>(zmax * scale) + 2 * margin + caption_h;
  cairo_surface_t* surf = nullptr;
  cairo_t* cr = white_canvas(W, H, surf);
  auto PX = [&](double u) { return margin + (u + umax) * scale; };
  auto PY = [&](double z) { return H - margin - z * scale; };
  for (const auto& q : d) {
    const double t = dmax > dmin ? (q.depth - dmin) / (dmax - dmin) : 0.5;  // 1 = farthest
    const double k = 0.85 - 0.35 * t;
    cairo_set_source_rgb(cr, k * 0.93, k * 0.80, k * 0.58);
    cairo_arc(cr, PX(q.u), PY(q.z), q.r * scale, 0, 2 * M_PI);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.35 * k, 0.3 * k, 0.2 * k);
    cairo_set_line_width(cr, 0.6);
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 2);
  cairo_move_to(cr, 10, PY(0)), cairo_line_to(cr, W - 10, PY(0)), cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
  cairo_set_line_width(cr, 3);
  for (const auto& f : flanks) {  // extended by a third of their length each way
    const double ext = (f.u_hi - f.u_lo) / 3, a = f.u_lo - ext, b = f.u_hi + ext;
    cairo_move_to(cr, PX(a), PY(f.intercept + f.slope * a));
    cairo_line_to(cr, PX(b), PY(f.intercept + f.slope * b));
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 2);
  const double bar = 0.010 * scale;
  cairo_move_to(cr, margin, H - 15), cairo_line_to(cr, margin + bar, H - 15), cairo_stroke(cr);
  text(cr, margin + bar + 8, H - 15, "10 mm", 8, 0.0, 0.5);
  double y = 12;
  for (const std::string& line : lines) text(cr, W / 2.0, y, line, 8.5, 0.5, 0.0), y += line_h;
  cairo_destroy(cr);
  save(surf, path);
}

namespace {

Rgb colour(double t, bool diverging) {
  t = std::clamp(t, 0.0, 1.0);
  // anchors: viridis-like for sequential, blue-white-red for diverging
  static const Rgb seq[] = {{0.267, 0.005, 0.329},
                            {0.231, 0.322, 0.545},
                            {0.128, 0.567, 0.551},
                            {0.369, 0.789, 0.383},
                            {0.993, 0.906, 0.144}};
  static const Rgb div[] = {
      {0.019, 0.188, 0.380}, {0.400, 0.655, 0.812}, {0.97, 0.97, 0.97}, {0.957, 0.647, 0.510}, {0.404, 0.0, 0.051}};
  const Rgb* a = diverging ? div : seq;
  const double x = t * 4;
  const int k = std::min(3, static_cast<int>(x));
  const double f = x - k;
  return {a[k].r + f * (a[k + 1].r - a[k].r), a[k].g + f * (a[k + 1].g - a[k].g), a[k].b + f * (a[k + 1].b - a[k].b)};
}

}  // namespace

namespace {

// The frame of an x-z picture: its border, ticks on the bottom and left edges in axis units (the
// coordinate in m x length_scale) and the axis labels. Shared by the field map and the network.
struct XzFrame {
  double L, T, wx, wz, scale;  // frame origin (px), extent (m), px per m
  double x_lo, z_lo;           // coordinates at the frame's left and bottom edges (m)
  double length_scale;         // axis units per m
  std::string unit;
  int z_ticks;  // about this many ticks along z
};

void xz_frame(cairo_t* cr, const XzFrame& f, int H) {
  auto X = [&](double x) { return f.L + (x - f.x_lo) * f.scale; };
  auto Z = [&](double z) { return f.T + f.wz * f.scale - (z - f.z_lo) * f.scale; };
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, f.L, f.T, f.wx * f.scale, f.wz * f.scale);
  cairo_stroke(cr);
  const double k = f.length_scale, xs = nice_step(f.wx * k, 8), zs = nice_step(f.wz * k, f.z_ticks);
  for (double v = std::ceil(f.x_lo * k / xs) * xs; v <= (f.x_lo + f.wx) * k + 1e-9; v += xs) {
    const double px = X(v / k);
    cairo_move_to(cr, px, f.T + f.wz * f.scale), cairo_line_to(cr, px, f.T + f.wz * f.scale + 5), cairo_stroke(cr);
    text(cr, px, f.T + f.wz * f.scale + 8, tick_label(v, xs), 8, 0.5, 0.0);
  }
  for (double v = std::ceil(f.z_lo * k / zs) * zs; v <= (f.z_lo + f.wz) * k + 1e-9; v += zs) {
    const double pz = Z(v / k);
    cairo_move_to(cr, f.L - 5, pz), cairo_line_to(cr, f.L, pz), cairo_stroke(cr);
    text(cr, f.L - 8, pz, tick_label(v, zs), 8, 1.0, 0.5);
  }
  text(cr, f.L + 0.5 * f.wx * f.scale, H - 25, "x (" + f.unit + ")", 8, 0.5, 0.0);
  text(cr, 18, f.T + 0.5 * f.wz * f.scale, "z (" + f.unit + ")", 8, 0.5, 0.0, true);
}

}  // namespace

void write_field_png(const std::string& path, const FieldMap& m) {
  const std::size_t n = static_cast<std::size_t>(m.nx) * m.nz;
  if (m.nx < 1 || m.nz < 1 || m.values.size() != n || (!m.valid.empty() && m.valid.size() != n))
    throw InputError("field picture " + path + ": values do not match the grid");
  double lo = m.lo, hi = m.hi;
  if (std::isnan(lo) || std::isnan(hi)) {
    double a = INFINITY, b = -INFINITY;
    for (std::size_t k = 0; k < n; ++k)
      if ((m.valid.empty() || m.valid[k]) && std::isfinite(m.values[k]))
        a = std::min(a, m.values[k]), b = std::max(b, m.values[k]);
    if (!std::isfinite(a)) a = 0, b = 1;
    if (m.diverging) b = std::max(std::fabs(a), std::fabs(b)), a = -b;
    if (b - a < 1e-300) b = a + 1;
    if (std::isnan(lo)) lo = a;
    if (std::isnan(hi)) hi = b;
  }
  const double wx = m.nx * m.dx, wz = m.nz * m.dz;
  const double scale = std::min(660.0 / wx, 430.0 / wz);  // at most 900 units wide
  const int L = 80, T = 50, R = 150, B = 60;
  const int W = static_cast<int>(wx * scale) + L + R, H = static_cast<int>(wz * scale) + T + B;
  cairo_surface_t* surf = nullptr;
  cairo_t* cr = white_canvas(W, H, surf);
  // cells centred on the nodes
  const double left = m.x0 - 0.5 * m.dx, bottom = m.z0 - 0.5 * m.dz;
  auto X = [&](double x) { return L + (x - left) * scale; };
  auto Z = [&](double z) { return T + wz * scale - (z - bottom) * scale; };
  for (int j = 0; j < m.nz; ++j)
    for (int i = 0; i < m.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * m.nx + i;
      if ((!m.valid.empty() && !m.valid[k]) || !std::isfinite(m.values[k]))
        cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
      else {
        const Rgb c = colour((m.values[k] - lo) / (hi - lo), m.diverging);
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
      }
      const double x = m.x0 + i * m.dx - 0.5 * m.dx, z = m.z0 + j * m.dz + 0.5 * m.dz;
      cairo_rectangle(cr, X(x), Z(z), m.dx * scale + 0.6, m.dz * scale + 0.6);
      cairo_fill(cr);
    }
  xz_frame(cr, {L, T, wx, wz, scale, left, bottom, m.length_scale, m.axis_unit, 6}, H);
  text(cr, W / 2.0, 15, m.title, 8.5, 0.5, 0.0);
  // colour bar
  const double bx = L + wx * scale + 30, bh = wz * scale;
  for (int p = 0; p < static_cast<int>(bh); ++p) {
    const Rgb c = colour(1.0 - p / bh, m.diverging);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_rectangle(cr, bx, T + p, 20, 1.5);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, bx, T, 20, bh);
  cairo_stroke(cr);
  const double cs = nice_step(hi - lo, 6);
  for (double v = std::ceil(lo / cs) * cs; v <= hi + 1e-9 * cs; v += cs) {
    const double py = T + (hi - v) / (hi - lo) * bh;
    cairo_move_to(cr, bx + 20, py), cairo_line_to(cr, bx + 25, py), cairo_stroke(cr);
    text(cr, bx + 28, py, tick_label(v, cs), 8, 0.0, 0.5);
  }
  text(cr, bx + 10, T - 18, m.unit, 8, 0.5, 0.0);
  cairo_destroy(cr);
  save(surf, path);
}

void write_network_png(const std::string& path, const NetworkPicture& p) {
  const std::size_t n = p.force.size();
  if (p.x1.size() != n || p.z1.size() != n || p.x2.size() != n || p.z2.size() != n)
    throw InputError("network picture " + path + ": the contact arrays differ in length");
  if (!(p.x_hi > p.x_lo && p.z_hi > p.z_lo)) throw InputError("network picture " + path + ": empty frame");
  const double wx = p.x_hi - p.x_lo, wz = p.z_hi - p.z_lo;
  const double scale = std::min(800.0 / wx, 460.0 / wz);  // at most 900 units wide
  const int L = 70, T = 45, R = 30, B = 55;
  const int W = static_cast<int>(wx * scale) + L + R, H = static_cast<int>(wz * scale) + T + B;
  cairo_surface_t* surf = nullptr;
  cairo_t* cr = white_canvas(W, H, surf);
  auto X = [&](double x) { return L + (x - p.x_lo) * scale; };
  auto Z = [&](double z) { return T + (p.z_hi - z) * scale; };
  double mean = 0;
  for (double f : p.force) mean += f;
  mean = n ? mean / n : 1.0;
  if (!(mean > 0)) mean = 1.0;
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (int pass = 0; pass < 2; ++pass)  // weak first, strong on top
    for (std::size_t k = 0; k < n; ++k) {
      const bool strong = p.force[k] > p.strong_factor * mean;
      if (strong != (pass == 1)) continue;
      if (strong)
        cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
      else
        cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
      cairo_set_line_width(cr, std::clamp(1.2 * p.force[k] / mean, 0.3, 6.0));
      cairo_move_to(cr, X(p.x1[k]), Z(p.z1[k]));
      cairo_line_to(cr, X(p.x2[k]), Z(p.z2[k]));
      cairo_stroke(cr);
    }
  xz_frame(cr, {L, T, wx, wz, scale, p.x_lo, p.z_lo, 1e3, "mm", 5}, H);
  char cap[160];
  std::snprintf(cap, sizeof cap, "  (%zu contacts; red: F > %.0f x mean = %.3g N)", n, p.strong_factor,
                p.strong_factor * mean);
  text(cr, W / 2.0, 14, p.title + cap, 8.5, 0.5, 0.0);
  cairo_destroy(cr);
  save(surf, path);
}

}  // namespace demcal::io
