// SPDX-License-Identifier: GPL-3.0-or-later
// Pictures (io/plot): axes of nonnegative quantities stop at 0 (before, the padding formula gave a
// misfit, a lost mass or z/D_t a negative range), every picture comes with a PDF beside it, and
// labels show words and symbols instead of code names.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "io/plot.hpp"
#include "support/run_demcal.hpp"

using namespace demcal::io;
namespace fs = std::filesystem;

TEST(Plot, NonnegativeQuantitiesGetNoNegativeAxis) {
  LinePlot misfit;  // a misfit from 0.01 to 0.5 with noise bars reaching below 0
  misfit.series.push_back({"misfit", {0.0, 0.1, 0.2, 0.3}, {0.5, 0.1, 0.01, 0.2}, {0.02, 0.05, 0.03, 0.02}});
  const PlotFrame f = line_plot_frame(misfit);
  EXPECT_EQ(f.y0, 0.0);
  EXPECT_EQ(f.x0, 0.0);
  EXPECT_GE(f.y1, 0.52);
  EXPECT_GE(f.x1, 0.3);
  LinePlot lost;  // a lost mass that starts at exactly 0
  lost.series.push_back({"lost", {0, 1, 2, 3}, {0, 0, 2.5, 7.0}, {}});
  EXPECT_EQ(line_plot_frame(lost).y0, 0.0);
  LinePlot z;  // z / D_t in a window of T: only the points inside count
  z.series.push_back({"z", {0, 0.5, 1.0, 1.5, 20.0}, {0, 0.2, 0.9, 0.95, 40.0}, {}});
  z.x_min = 0, z.x_max = 1.5;
  const PlotFrame w = line_plot_frame(z);
  EXPECT_EQ(w.x0, 0.0);
  EXPECT_EQ(w.x1, 1.5);
  EXPECT_EQ(w.y0, 0.0);
  EXPECT_LT(w.y1, 2.0) << "the point at T = 20 lies outside the window";
  LinePlot aor;  // an angle between 20 and 30 deg: the axis need not start at 0
  aor.series.push_back({"aor", {0.1, 0.2, 0.3}, {21.0, 25.0, 29.0}, {}});
  EXPECT_GT(line_plot_frame(aor).y0, 10.0);
  LinePlot signed_;  // a signed quantity keeps its negative side
  signed_.series.push_back({"w", {0, 1}, {-2.0, 1.0}, {}});
  EXPECT_LT(line_plot_frame(signed_).y0, -2.0 + 1e-9);
}

TEST(Plot, LabelsShowWordsAndSymbols) {
  EXPECT_EQ(display_text("rolling_friction"), "rolling friction \u03bc\u1d63");
  EXPECT_EQ(display_text("friction"), "sliding friction \u03bc\u209b");
  EXPECT_EQ(display_text("prep_rolling_friction"), "preparation rolling friction");
  EXPECT_EQ(display_text("youngs_modulus"), "Young's modulus E");
  EXPECT_EQ(display_text("restitution"), "restitution coefficient");
  EXPECT_EQ(display_text("AoR (deg, mean +- s.e. over 2 seeds)"), "AoR (\u00b0, mean \u00b1 s.e. over 2 seeds)");
  EXPECT_EQ(display_text("misfit (deg^2)"), "misfit (deg\u00b2)");
  EXPECT_EQ(display_text("silhouette 28.0 deg"), "silhouette 28.0\u00b0");
  EXPECT_EQ(display_text("z / D_t"), "z / D\u209c");
  EXPECT_EQ(display_text("strong contacts (F_n > 2 x mean)"), "strong contacts (F\u2099 > 2 \u00d7 mean)");
  EXPECT_EQ(display_text("angle of repose against friction"), "angle of repose against sliding friction \u03bc\u209b");
  EXPECT_EQ(display_text("frictionless settling"), "frictionless settling");
}

namespace {
// A line plot titled `title` (line.png) and a bar chart (bars.png) in d; returns the line plot.
LinePlot line_and_bars(const fs::path& d, const std::string& title) {
  LinePlot p;
  p.title = title;
  p.series.push_back({"s", {0, 1, 2}, {1, 2, 3}, {}});
  write_png((d / "line.png").string(), p);
  BarChart b;
  b.categories = {"a", "b"};
  b.series.push_back({"v", {1, 2}, {}, {}});
  write_bar_png((d / "bars.png").string(), b);
  return p;
}
}  // namespace

TEST(Plot, EveryPictureComesWithAPdf) {
  const fs::path d = demcal::testing::fresh_dir("demcal_plot_pdf");
  const LinePlot p = line_and_bars(d, "a test");
  write_panels_png((d / "panels.png").string(), {p, p, p}, 2);
  for (const char* stem : {"line", "bars", "panels"}) {
    for (const char* ext : {".png", ".pdf"})
      EXPECT_GT(fs::file_size(d / (std::string(stem) + ext)), 500u) << stem << ext;
    std::ifstream f(d / (std::string(stem) + ".pdf"), std::ios::binary);
    std::string head(4, '\0');
    f.read(head.data(), 4);
    EXPECT_EQ(head, "%PDF") << stem;
  }
  EXPECT_THROW(write_png((d / "no_such_dir" / "x.png").string(), p), demcal::OutputError);
}

// results/piv/twin (867f372): the label "parabola: minimum 0.4346, interval [0.2655, 0.6037] (not
// identified)" ran past the picture's right edge, cut at "(no". A legend label too wide for its
// column is wrapped at spaces onto further lines; nothing is drawn in the picture's right margin.
TEST(Plot, ALongLegendLabelWrapsInsideThePicture) {
  const fs::path d = demcal::testing::fresh_dir("demcal_plot_legend");
  LinePlot p;
  p.title = "weighted misfit against rolling_friction";
  p.series.push_back({"evaluation", {0, 0.4, 0.8}, {0.2, 0.03, 0.05}, {}, false, true});
  p.series.push_back({"parabola: minimum 0.4346, interval [0.2655, 0.6037] (not identified)",
                      {0.1, 0.4, 0.6},
                      {0.1, 0.034, 0.05},
                      {},
                      true,
                      false});
  write_png((d / "legend.png").string(), p);
  const cv::Mat img = cv::imread((d / "legend.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  int dark = 0;  // pixels of text or lines in the 12 px right margin
  for (int y = 0; y < img.rows; ++y)
    for (int x = img.cols - 12; x < img.cols; ++x) dark += img.at<unsigned char>(y, x) < 200;
  EXPECT_EQ(dark, 0) << "something is drawn in the right margin of " << img.cols << " px";
}

// Issue 30 item 14: a legend entry is drawn as its series is. Along the row of the first entry,
// the 18 px of its symbol right of the frame are: solid for a line, broken for a dashed line, a
// round marker with blank ends for markers only (all were filled squares before).
TEST(Plot, ALegendEntryIsDrawnAsItsSeries) {
  const fs::path d = demcal::testing::fresh_dir("demcal_plot_symbols");
  auto symbol_row = [&](PlotSeries s) {
    LinePlot p;
    s.label = "series";
    s.x = {0, 1}, s.y = {1, 2};
    p.series = {s};
    write_png((d / "s.png").string(), p);
    const cv::Mat img = cv::imread((d / "s.png").string(), cv::IMREAD_COLOR);
    // the layout's units in pixels: a 900-unit canvas drawn 175 mm wide, its layout scaled with its
    // 8 pt text (io/plot.cpp, u())
    const double k = img.cols / 900.0 * (8.0 * 900.0 / (175.0 / 25.4 * 72.0) / 14.0);
    const int y = static_cast<int>(std::lround(62 * k));  // the first entry's row: the frame's top (50) + 12
    int frame = -1;  // the frame's right edge: the first dark grey pixel right of the middle (antialiased)
    auto dark = [&](int x) {
      const cv::Vec3b c = img.at<cv::Vec3b>(y, x);
      return c[0] < 170 && c[1] < 170 && c[2] < 170 && std::abs(int(c[0]) - int(c[2])) < 30;
    };
    for (int x = img.cols / 2; x < img.cols && frame < 0; ++x)
      if (dark(x)) frame = x;
    while (frame >= 0 && frame + 1 < img.cols && dark(frame + 1)) ++frame;  // its last dark pixel
    std::string row;                // '#' coloured, '.' blank, over the symbol's 18 px (frame + 14 ...)
    for (int i = 0; i < 18; ++i) {  // lx = the frame's edge + 14, one sample per unit
      const int x = frame + static_cast<int>(std::lround((14 + i + 0.5) * k));
      const cv::Vec3b c = img.at<cv::Vec3b>(y, x);
      const bool coloured = std::abs(int(c[0]) - int(c[2])) > 40;  // the palette's blue, not grey or white
      row += coloured ? '#' : '.';
    }
    return row;
  };
  PlotSeries solid{"", {}, {}, {}, true, false, 0, false}, dashed{"", {}, {}, {}, true, false, 0, true};
  PlotSeries dots{"", {}, {}, {}, false, true, 0, false};
  const std::string a = symbol_row(solid), b = symbol_row(dashed), c = symbol_row(dots);
  EXPECT_EQ(a, std::string(18, '#')) << a;
  EXPECT_NE(b.find('.'), std::string::npos) << b;
  EXPECT_GE(std::count(b.begin(), b.end(), '#'), 8) << b;
  EXPECT_EQ(c.front(), '.') << c;
  EXPECT_EQ(c.back(), '.') << c;
  EXPECT_GE(std::count(c.begin(), c.end(), '#'), 5) << c;
}

// Issue 30 item 13: the PDFs were 900 x 600 pt, so at a journal's column their text was about 3 pt.
// Every picture is drawn 175 mm wide (a double column; the PDF 496 pt, the PNG 1378 px at 200 dpi)
// with its text at 8-9 pt: the title's capitals, 0.73 em high in DejaVu Sans, measure 9 pt.
TEST(Plot, EveryFigureIsADoubleColumnWideWithItsTextAt8To9Points) {
  const fs::path d = demcal::testing::fresh_dir("demcal_plot_size");
  LinePlot q = line_and_bars(d, "HHHH");
  q.width = 600, q.height = 420;
  write_panels_png((d / "panels.png").string(), {q, q, q}, 3);
  FieldMap m;
  m.nx = 40, m.nz = 20, m.dx = m.dz = 0.005;
  m.values.assign(800, 1.0);
  m.title = "field";
  write_field_png((d / "field.png").string(), m);
  for (const char* stem : {"line", "bars", "panels", "field"}) {
    std::ifstream f(d / (std::string(stem) + ".pdf"), std::ios::binary);
    const std::string pdf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const auto at = pdf.find("/MediaBox [");
    ASSERT_NE(at, std::string::npos) << stem;
    double x0 = -1, y0 = -1, w = 0, h = 0;
    std::sscanf(pdf.c_str() + at, "/MediaBox [ %lf %lf %lf %lf", &x0, &y0, &w, &h);
    EXPECT_NEAR(w, 175.0 / 25.4 * 72.0, 0.5) << stem;  // pt
    const cv::Mat img = cv::imread((d / (std::string(stem) + ".png")).string(), cv::IMREAD_GRAYSCALE);
    EXPECT_EQ(img.cols, static_cast<int>(std::lround(175.0 / 25.4 * 200.0))) << stem;
    EXPECT_NEAR(img.rows / h, 200.0 / 72.0, 0.02) << stem;  // the PNG is the PDF at 200 dpi
  }
  // the title: dark rows above the frame, in the middle columns
  const cv::Mat img = cv::imread((d / "line.png").string(), cv::IMREAD_GRAYSCALE);
  const double px_per_pt = 200.0 / 72.0, frame_top = 50 * img.cols / 900.0;
  int top = img.rows, bottom = -1;
  for (int y = 0; y < static_cast<int>(frame_top) - 4; ++y)
    for (int x = img.cols / 4; x < img.cols / 2; ++x)
      if (img.at<unsigned char>(y, x) < 128) top = std::min(top, y), bottom = std::max(bottom, y);
  ASSERT_GE(bottom, top);
  const double cap_pt = (bottom - top + 1) / px_per_pt, em_pt = cap_pt / 0.729;
  EXPECT_NEAR(em_pt, 9.0, 0.5) << "the title's capitals are " << cap_pt << " pt high";
}
