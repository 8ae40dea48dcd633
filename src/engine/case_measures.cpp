// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/case_measures.hpp"

#include <algorithm>
#include <cmath>

#include "measure/field_shape.hpp"
#include "measure/strain.hpp"

namespace demcal::engine {

using experiments::GridFrame;

namespace {

const measure::DisplacementGrid* frame_near(const std::vector<GridFrame>& frames, double t, double tolerance) {
  const GridFrame* best = nullptr;
  for (const GridFrame& f : frames)
    if (!best || std::fabs(f.t - t) < std::fabs(best->t - t)) best = &f;
  return best && std::fabs(best->t - t) <= tolerance ? &best->whole : nullptr;
}

struct Line {
  double slope = NAN, r2 = NAN;
};
Line least_squares(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return {};
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = 0; k < x.size(); ++k)
    sx += x[k], sy += y[k], sxx += x[k] * x[k], sxy += x[k] * y[k], syy += y[k] * y[k];
  const double vx = n * sxx - sx * sx, vy = n * syy - sy * sy, cxy = n * sxy - sx * sy;
  Line l;
  if (vx > 0) l.slope = cxy / vx;
  if (x.size() >= 3 && vx > 0 && vy > 0) l.r2 = cxy * cxy / (vx * vy);
  return l;
}

// The realisation's rows against T = t / T_c, with one column; empty without T_c or the column.
struct Series {
  std::vector<double> T, y;
};
Series series_of(const SinkholeOutputs& r, const std::string& column) {
  Series s;
  const auto Tc = r.summary["critical_time_s"].value<double>();
  if (!Tc || !(*Tc > 0) || std::find(r.columns.begin(), r.columns.end(), column) == r.columns.end()) return s;
  for (std::size_t q = 0; q < r.rows.size(); ++q) s.T.push_back(r.col(q, "t_s") / *Tc), s.y.push_back(r.col(q, column));
  return s;
}

double value_at(const Series& s, double T) {
  for (std::size_t q = 1; q < s.T.size(); ++q)
    if (s.T[q] >= T && s.T[q - 1] <= T) {
      const double a = s.T[q] > s.T[q - 1] ? (T - s.T[q - 1]) / (s.T[q] - s.T[q - 1]) : 1.0;
      return s.y[q - 1] + a * (s.y[q] - s.y[q - 1]);
    }
  return NAN;
}

double rise(const SinkholeOutputs& r, bool r2) {
  const Series s = series_of(r, "z_whole_over_Dt");
  const double a = first_crossing(s.T, s.y, 0.1), b = first_crossing(s.T, s.y, 0.9);
  if (std::isnan(a) || std::isnan(b)) return NAN;
  if (!r2) return b - a;
  std::vector<double> x, y;
  for (std::size_t q = 0; q < s.T.size(); ++q)
    if (s.T[q] >= a && s.T[q] <= b) x.push_back(s.T[q]), y.push_back(s.y[q]);
  return least_squares(x, y).r2;
}

double strong(const SinkholeOutputs& r, const std::string& which) {
  const Series s = series_of(r, "strong_percent");
  std::vector<double> x, y;
  double peak = -1, peak_T = NAN;
  for (std::size_t q = 0; q < s.T.size(); ++q) {
    if (s.T[q] < 0 || s.T[q] > 1 + 1e-12 || std::isnan(s.y[q])) continue;
    x.push_back(s.T[q]), y.push_back(s.y[q]);
    if (s.T[q] > 0 && s.y[q] > peak) peak = s.y[q], peak_T = s.T[q];
  }
  if (which == "strong_slope_pp") return least_squares(x, y).slope;
  if (which == "strong_peak_T") return peak_T;
  return std::isnan(peak_T) ? NAN : peak - value_at(s, 1.0);
}

double arch_ratio(const SinkholeOutputs& r) {
  const auto st2 = r.summary["stage2_s"].value<double>();
  const auto Tc = r.summary["critical_time_s"].value<double>();
  if (!st2 || !Tc || std::isnan(*st2)) return NAN;
  const Series g = series_of(r, "strong_percent_gate_zone"), sh = series_of(r, "strong_percent_shoulders");
  if (g.T.empty() || sh.T.empty()) return NAN;
  const double T2 = *st2 / *Tc, a = value_at(g, T2), b = value_at(sh, T2);
  return b > 0 ? a / b : NAN;
}

}  // namespace

double first_crossing(const std::vector<double>& T, const std::vector<double>& y, double level) {
  for (std::size_t q = 0; q < T.size(); ++q) {
    if (!(y[q] >= level)) continue;
    if (q == 0 || y[q] == y[q - 1]) return T[q];
    return T[q - 1] + (level - y[q - 1]) / (y[q] - y[q - 1]) * (T[q] - T[q - 1]);
  }
  return NAN;
}

Measures field_measures(const experiments::SinkholeSpec& spec, const std::vector<GridFrame>& frames, double Tc) {
  const double thr = spec.threshold;
  const double tol = 1.5 * spec.observe_interval;  // an observation within one and a half intervals
  Measures m;
  const measure::DisplacementGrid* g = std::isnan(Tc) ? nullptr : frame_near(frames, Tc, tol);
  const measure::DisplacementGrid* g15 = std::isnan(Tc) ? nullptr : frame_near(frames, 1.5 * Tc, tol);
  m.emplace_back("max_w_mm_at_tc", g ? 1e3 * measure::max_settlement(*g) : NAN);
  m.emplace_back("max_w_mm_at_T1_5", g15 ? 1e3 * measure::max_settlement(*g15) : NAN);
  if (!g) {
    for (const char* k : {"settled_area_mm2_at_tc", "surface_width_mm_at_tc", "gate_level_width_mm_at_tc",
                          "slip_width_ratio_at_tc", "widening_slope_at_tc", "strain_zone_width_mm_at_half_depth",
                          "strain_zone_height_mm", "strain_zone_width_mm", "strain_zone_aspect"})
      m.emplace_back(k, NAN);
    return m;
  }
  const int top = measure::surface_row(*g);
  const double surface = top < 0 ? NAN : measure::row_width(*g, top, thr);
  const double gate = measure::row_width(*g, measure::row_nearest(*g, 0.5 * spec.gate_width), thr);
  m.emplace_back("settled_area_mm2_at_tc", 1e6 * measure::settled_area(*g, thr));
  m.emplace_back("surface_width_mm_at_tc", 1e3 * surface);
  m.emplace_back("gate_level_width_mm_at_tc", 1e3 * gate);
  m.emplace_back("slip_width_ratio_at_tc", gate > 0 ? surface / gate : NAN);
  m.emplace_back("widening_slope_at_tc", measure::widening_slope(*g, thr));
  const measure::StrainField s = measure::strain_field(*g);
  const auto zone = measure::strain_zone(s, 0.01);
  const measure::ZoneExtent e = measure::zone_extent(*g, zone);
  m.emplace_back("strain_zone_width_mm_at_half_depth",
                 1e3 * measure::zone_row_width(*g, measure::row_nearest(*g, 0.5 * spec.soil_height), zone));
  m.emplace_back("strain_zone_height_mm", 1e3 * e.height);
  m.emplace_back("strain_zone_width_mm", 1e3 * e.width);
  m.emplace_back("strain_zone_aspect", e.width > 0 ? e.height / e.width : NAN);
  return m;
}

const std::vector<std::string>& series_measure_names() {
  static const std::vector<std::string> names = {
      "rise_T", "rise_R2", "strong_peak_T", "strong_peak_drop_pp", "strong_slope_pp", "arch_ratio_stage2"};
  return names;
}

double series_measure(const SinkholeOutputs& r, const std::string& name) {
  if (name == "rise_T") return rise(r, false);
  if (name == "rise_R2") return rise(r, true);
  if (name == "arch_ratio_stage2") return arch_ratio(r);
  return strong(r, name);
}

}  // namespace demcal::engine
