// SPDX-License-Identifier: GPL-3.0-or-later
#include "piv/pile_photo.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <tuple>

#include "core/error.hpp"
#include "core/replaced_file.hpp"

namespace demcal::piv {

namespace {

constexpr double kDeg = 180.0 / M_PI;

[[noreturn]] void fail(const PilePhotoSpec& s, const std::string& why) {
  throw InputError("pile photo '" + s.path + "': " + why);
}

double scale_of(const PilePhotoSpec& s) {
  if (s.m_per_px > 0) return s.m_per_px;
  if (s.scale_points.size() == 4 && s.scale_distance > 0) {
    const double d = std::hypot(s.scale_points[2] - s.scale_points[0], s.scale_points[3] - s.scale_points[1]);
    if (!(d > 0)) fail(s, "the two scale points coincide");
    return s.scale_distance / d;
  }
  fail(s, "no scale: give m_per_px, or scale_points = [x1, y1, x2, y2] px with scale_distance (m)");
}

// Least-squares slope of y on x; false for fewer than 3 points.
bool slope_of(const std::vector<double>& x, const std::vector<double>& y, double& slope) {
  const std::size_t n = x.size();
  if (n < 3) return false;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i] / n, my += y[i] / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my);
  if (!(sxx > 0)) return false;
  slope = sxy / sxx;
  return true;
}

// The pile mask, floor horizontal at row `floor_row`, everything below removed.
cv::Mat pile_mask(const PilePhotoSpec& s, double& tilt, int& floor_row) {
  if (!std::filesystem::is_regular_file(s.path)) fail(s, "no such file");
  cv::Mat grey = cv::imread(s.path, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) fail(s, "cannot read it (expected PNG, TIFF, JPEG or BMP)");
  if (s.floor_line.size() != 4) fail(s, "no floor line: give floor_line = [x1, y1, x2, y2] px, two points on it");
  const double x1 = s.floor_line[0], y1 = s.floor_line[1], x2 = s.floor_line[2], y2 = s.floor_line[3];
  if (!(std::fabs(x2 - x1) > 0)) fail(s, "the floor line's two points must differ in x");
  tilt = std::atan2(y2 - y1, x2 - x1);
  cv::Mat mask;
  cv::threshold(grey, mask, 0, 255, (s.dark_pile ? cv::THRESH_BINARY_INV : cv::THRESH_BINARY) | cv::THRESH_OTSU);
  // rotate so that the floor is horizontal (a positive tilt: the floor falls to the right in the image)
  const cv::Mat R =
      cv::getRotationMatrix2D(cv::Point2f(static_cast<float>(x1), static_cast<float>(y1)), tilt * kDeg, 1.0);
  cv::Mat level;
  cv::warpAffine(mask, level, R, mask.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  floor_row = static_cast<int>(std::floor(y1));
  if (floor_row <= 0 || floor_row >= level.rows) fail(s, "the floor line lies outside the image");
  level.rowRange(std::max(0, floor_row - 1), level.rows).setTo(0);  // the floor (a plate, its edge) and below
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(level, labels, stats, centroids, 8);
  int best = -1, area = 0;
  for (int k = 1; k < n; ++k)
    if (stats.at<int>(k, cv::CC_STAT_AREA) > area) area = stats.at<int>(k, cv::CC_STAT_AREA), best = k;
  if (best < 0 || area < 100) fail(s, "no pile found above the floor line (is dark_pile right?)");
  return labels == best;
}

}  // namespace

PilePhotoAngle measure_pile_photo(const PilePhotoSpec& s) {
  if (!(s.band_lo >= 0 && s.band_lo < s.band_hi && s.band_hi <= 1)) fail(s, "need 0 <= band_lo < band_hi <= 1");
  if (!(s.grain_diameter > 0)) fail(s, "grain_diameter (m) must be > 0: a flank must span three grains");
  const double m = scale_of(s);
  PilePhotoAngle out;
  double tilt = 0;
  int floor_row = 0;
  cv::Mat pile;
  try {
    pile = pile_mask(s, tilt, floor_row);
  } catch (const cv::Exception& e) {
    fail(s, std::string("OpenCV cannot process it (") + e.err + ")");
  }
  out.tilt_deg = tilt * kDeg;
  // top edge: height (m above the floor) per column, -1 where the column holds no pile
  std::vector<double> top(pile.cols, -1.0);
  for (int c = 0; c < pile.cols; ++c)
    for (int r = 0; r < floor_row; ++r)
      if (pile.at<unsigned char>(r, c)) {
        top[c] = (floor_row - r) * m;
        break;
      }
  int peak = 0;
  for (int c = 0; c < pile.cols; ++c)
    if (top[c] > top[peak]) peak = c;
  const double H = top[peak], lo = s.band_lo * H, hi = s.band_hi * H;
  out.pile_height_m = H;
  std::vector<double> xl, yl, xr, yr;
  for (int c = 0; c < pile.cols; ++c) {
    if (!(top[c] >= lo && top[c] <= hi)) continue;
    (c < peak ? xl : xr).push_back((c + 0.5) * m);
    (c < peak ? yl : yr).push_back(top[c]);
  }
  auto span = [](const std::vector<double>& x) { return x.empty() ? 0.0 : x.back() - x.front(); };
  out.left_span_m = span(xl), out.right_span_m = span(xr);
  double sl = 0, sr = 0;
  for (const auto& [side, x, y, slope] :
       {std::tuple<const char*, std::vector<double>*, std::vector<double>*, double*>{"left", &xl, &yl, &sl},
        {"right", &xr, &yr, &sr}}) {
    if (span(*x) < 3 * s.grain_diameter || !slope_of(*x, *y, *slope))
      fail(s, std::string("the ") + side + " flank spans " + std::to_string(span(*x) * 1e3) +
                  " mm in the height band, less than three grain diameters (" + std::to_string(3e3 * s.grain_diameter) +
                  " mm): is the floor line, the scale or the threshold right?");
  }
  out.left_deg = std::atan(sl) * kDeg, out.right_deg = std::atan(-sr) * kDeg;
  out.mean_deg = 0.5 * (out.left_deg + out.right_deg);
  out.spread_deg = 0.5 * std::fabs(out.left_deg - out.right_deg);
  // two flanks: sd = |L - R| / sqrt(2), standard error of their mean = sd / sqrt(2) = |L - R| / 2
  out.standard_error = out.spread_deg;
  return out;
}

RenderedPhoto render_pile_photo(const std::string& path, const std::vector<double>& x, const std::vector<double>& z,
                                const std::vector<double>& radius, const PhotoRender& o) {
  if (x.empty() || x.size() != z.size() || x.size() != radius.size())
    throw InputError("pile photo: the pile has no particles (or mismatched arrays)");
  double umax = 0, zmax = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    umax = std::max(umax, std::fabs(x[i]) + radius[i]), zmax = std::max(zmax, z[i] + radius[i]);
  const double px = o.pixel;
  const int w = static_cast<int>(std::ceil(2 * umax / px)) + 2 * o.margin_px;
  const int floor_row = static_cast<int>(std::ceil(zmax / px)) + o.margin_px;  // the floor's top edge
  const int h = floor_row + o.floor_px + o.margin_px;
  cv::RNG rng(o.seed);
  cv::Mat img(h, w, CV_32F);
  for (int r = 0; r < h; ++r)  // light background, lit from the left
    for (int c = 0; c < w; ++c) img.at<float>(r, c) = static_cast<float>(225.0 - 35.0 * c / w);
  img.rowRange(floor_row, floor_row + o.floor_px).setTo(45.0);  // the floor plate
  for (std::size_t i = 0; i < x.size(); ++i) {                  // each grain a disc, its own grey level
    const float grey = static_cast<float>(rng.uniform(40.0, 90.0));
    const double cu = (x[i] + umax) / px + o.margin_px, cz = floor_row - z[i] / px, rr = radius[i] / px;
    for (int r = std::max(0, static_cast<int>(cz - rr)); r <= std::min(h - 1, static_cast<int>(cz + rr) + 1); ++r)
      for (int c = std::max(0, static_cast<int>(cu - rr)); c <= std::min(w - 1, static_cast<int>(cu + rr) + 1); ++c)
        if ((c + 0.5 - cu) * (c + 0.5 - cu) + (r + 0.5 - cz) * (r + 0.5 - cz) < rr * rr) img.at<float>(r, c) = grey;
  }
  const cv::Point2f centre(0.5f * w, static_cast<float>(floor_row));
  const cv::Mat R = cv::getRotationMatrix2D(centre, -o.tilt_deg, 1.0);  // a camera turned by tilt_deg
  cv::Mat turned;
  cv::warpAffine(img, turned, R, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  if (o.blur_px > 0) cv::GaussianBlur(turned, turned, cv::Size(0, 0), o.blur_px);
  cv::Mat noise(h, w, CV_32F);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, o.noise);
  turned += noise;
  cv::Mat out;
  turned.convertTo(out, CV_8U);
  std::vector<unsigned char> bytes;
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) ext = ".png";
  if (!cv::imencode(ext, out, bytes)) throw OutputError("pile photo '" + path + "': cannot encode it as " + ext);
  replace_file(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), "pile photo");
  RenderedPhoto rp;
  rp.width = w, rp.height = h, rp.m_per_px = px;
  for (double cx : {0.1 * w, 0.9 * w}) {  // two points on the floor line, turned with the image
    const double X = R.at<double>(0, 0) * cx + R.at<double>(0, 1) * floor_row + R.at<double>(0, 2);
    const double Y = R.at<double>(1, 0) * cx + R.at<double>(1, 1) * floor_row + R.at<double>(1, 2);
    rp.floor_line.push_back(X), rp.floor_line.push_back(Y);
  }
  return rp;
}

}  // namespace demcal::piv
