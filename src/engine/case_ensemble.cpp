// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/report.hpp"
#include "engine/case_ensemble.hpp"
#include "engine/case_measures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/toml_reader.hpp"
#include "core/replaced_file.hpp"
#include "io/csv_table.hpp"
#include "io/plot.hpp"
#include "version.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

constexpr const char* kAtTc[] = {"lost_mass_kg", "surface_settlement_mm", "z_whole_over_Dt", "z_front_over_Dt"};

std::string seed_dir(std::uint64_t seed) { return "seed_" + std::to_string(seed); }

// Each realisation's column against its own T = t / T_c (scaled); realisations without T_c or
// without the column (a series of an earlier build) are left out.
void normalised_series(const std::vector<SinkholeOutputs>& runs, const std::string& column, double scale,
                       std::vector<std::vector<double>>& xs, std::vector<std::vector<double>>& ys) {
  for (const auto& r : runs) {
    const auto Tc = r.summary["critical_time_s"].value<double>();
    if (!Tc || std::isnan(*Tc) || std::find(r.columns.begin(), r.columns.end(), column) == r.columns.end()) continue;
    xs.emplace_back(), ys.emplace_back();
    for (std::size_t q = 0; q < r.rows.size(); ++q)
      xs.back().push_back(r.col(q, "t_s") / *Tc), ys.back().push_back(scale * r.col(q, column));
  }
}

// A series column at time t (linear between rows; NaN outside the series).
double at_time(const SinkholeOutputs& r, const std::string& column, double t) {
  std::vector<double> ts, ys;
  for (std::size_t q = 0; q < r.rows.size(); ++q) ts.push_back(r.col(q, "t_s")), ys.push_back(r.col(q, column));
  const calib::Band b = calib::band_on_grid({ts}, {ys}, {t});
  return b.mean[0];
}

double summary_number(const SinkholeOutputs& r, const std::string& k) {
  const auto v = r.summary[k].value<double>();
  return v ? *v : NAN;
}

// The measurements an ensemble reports, in the order of its tables.
std::vector<std::string> measurement_names(const SinkholeOutputs& first) {
  std::vector<std::string> names = engine::sinkhole_summary_measurements();
  for (const char* c : kAtTc) names.push_back(std::string(c) + "_at_tc");
  for (const auto& n : series_measure_names()) names.push_back(n);
  // the case's own inputs, the same in every realisation, are not measurements
  const std::vector<std::string> inputs = {"soil_height_m", "gate_width_m",      "scale", "thickness_m",
                                           "threads",       "target_void_ratio", "seed"};
  for (const auto& [k, v] : first.summary) {
    const std::string key(k.str());
    if (std::find(inputs.begin(), inputs.end(), key) != inputs.end()) continue;
    if ((v.is_floating_point() || v.is_integer()) && std::find(names.begin(), names.end(), key) == names.end())
      names.push_back(key);
  }
  return names;
}

void say(const CaseRunOptions& o, const char* fmt, const std::string& a, const std::string& b = "") {
  if (o.quiet) return;
  report::printf(fmt, a.c_str(), b.c_str());
}

}  // namespace

SinkholeCase with_reused_fit(const SinkholeCase& c, const std::string& first_dir) {
  SinkholeCase one = c;
  if (!c.reuse_fit || c.fit.empty()) return one;
  const fs::path dir(first_dir);
  const fs::path file = fs::exists(dir / "summary.toml") ? dir / "summary.toml" : dir / "packing_summary.toml";
  if (!fs::exists(file)) return one;
  const toml::table t = io::parse_toml(io::read_config_file(file.string()), file.string());
  for (auto& p : one.fit)
    if (const auto v = t["fitted_" + p.range.name].value<double>(); v && *v >= p.range.lo && *v <= p.range.hi)
      p.range.initial = *v;
  return one;
}

namespace {

// Runs realisation `seed` in dir unless it finished earlier (resumes one that was interrupted).
void run_realisation(const SinkholeCase& c, const CaseRunOptions& o, std::uint64_t seed, const fs::path& dir,
                     const std::string& which) {
  if (fs::exists(dir / (o.packing_only ? "packing_summary.toml" : "summary.toml"))) {
    say(o, "\n== realisation %s: finished earlier, read from %s\n", which, dir.string());
    return;
  }
  say(o, "\n== realisation %s -> %s\n", which, dir.string());
  SinkholeCase one = c;
  one.spec.seed = seed;
  one.realisations = {{seed}, std::nullopt};
  CaseRunOptions ro = o;
  ro.out_dir = dir.string();
  ro.resume = o.resume || fs::exists(dir / "packing_fit.log.h5") || fs::exists(dir / "packing.h5");
  const int rc = run_sinkhole_case(one, ro);
  if (rc != 0)
    throw SimulationError(
        "ensemble: realisation seed " + std::to_string(seed) + " ended with status " + std::to_string(rc), 0);
}

}  // namespace

void run_case_realisation(const SinkholeCase& c, const CaseRunOptions& o, std::uint64_t seed, const std::string& dir) {
  run_realisation(c, o, seed, dir, "seed " + std::to_string(seed));
}

std::string seed_folder(std::uint64_t seed) { return seed_dir(seed); }

namespace {

std::string g6(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

void write_tables(const fs::path& out, const SinkholeCase& c, const EnsembleOutputs& e,
                  const std::vector<std::string>& names, const std::string& rule_text) {
  ReplacedFile csv(out / "ensemble.csv");
  csv << "seed";
  for (const auto& n : names) csv << "," << n;
  csv << "\n";
  std::vector<std::vector<double>> cols;
  for (const auto& n : names) cols.push_back(e.values(n));
  for (std::size_t k = 0; k < e.seeds.size(); ++k) {
    csv << e.seeds[k];
    for (const auto& col : cols) csv << "," << g6(col[k]);
    csv << "\n";
  }
  csv.commit();
  ReplacedFile toml(out / "ensemble.toml"), md(out / "ensemble.md");
  toml << "# demcal " << DEMCAL_VERSION << ": ensemble of sinkhole case " << c.name << " (" << c.source << ")\n"
       << "# per measurement: n realisations that measured it, mean, sd, standard error and the 95 % interval of\n"
       << "# the mean (Student t, n - 1 degrees of freedom)\ncase = \"" << c.name << "\"\ncode_version = \""
       << DEMCAL_VERSION << "\"\nrealisations = " << e.seeds.size() << "\nseeds = [";
  for (std::size_t k = 0; k < e.seeds.size(); ++k) toml << (k ? ", " : "") << e.seeds[k];
  toml << "]\n" << rule_text;
  md << "# Sinkhole case " << c.name << ": " << e.seeds.size() << " realisations\n\n"
     << "Made by `demcal run " << c.source << "` (demcal " << DEMCAL_VERSION
     << "). Each realisation is an independent packing and drainage (seeds";
  for (auto s : e.seeds) md << " " << s;
  md << "). Mean, standard error and 95 % interval of the mean (Student t, n - 1 degrees of freedom).\n\n"
     << "| measurement | n | mean | sd | standard error | 95 % interval | per realisation "
        "|\n|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < names.size(); ++i) {
    const calib::Estimate s = calib::estimate(cols[i]);
    toml << "\n[" << names[i] << "]\nn = " << s.n << "\nmean = " << g6(s.mean) << "\nsd = " << g6(s.sd)
         << "\nstandard_error = " << g6(s.standard_error) << "\nci95_lo = " << g6(s.lo) << "\nci95_hi = " << g6(s.hi)
         << "\n";
    md << "| " << names[i] << " | " << s.n << " | " << g6(s.mean) << " | " << g6(s.sd) << " | " << g6(s.standard_error)
       << " | [" << g6(s.lo) << ", " << g6(s.hi) << "] |";
    for (double v : cols[i]) md << " " << g6(v);
    md << " |\n";
  }
  toml.commit();
  md.commit();
}

// The mean of a band with its edges dashed, and each realisation thin: one picture.
void band_picture(const fs::path& png, const std::string& title, const std::string& ylabel,
                  const std::vector<SinkholeOutputs>& runs, const std::string& column, const std::vector<double>& grid,
                  double scale) {
  io::LinePlot p{title, "T = t / T_c", ylabel, {}, {}};
  p.x_min = 0, p.x_max = io::kNormalisedTimeWindow;
  std::vector<std::vector<double>> xs, ys;
  normalised_series(runs, column, scale, xs, ys);
  for (std::size_t k = 0; k < xs.size(); ++k) p.series.push_back({"", xs[k], ys[k], {}, true, false, 5});
  const calib::Band b = calib::band_on_grid(xs, ys, grid);
  const int n = b.n.empty() ? 0 : *std::max_element(b.n.begin(), b.n.end());
  p.series.push_back({"mean of " + std::to_string(n) + " realisations", b.x, b.mean, {}, true, false, 0});
  io::PlotSeries lo{"95 % band of the mean", b.x, b.lo, {}, true, false, 0, true},
      hi{"", b.x, b.hi, {}, true, false, 0, true};
  p.series.push_back(lo), p.series.push_back(hi);
  if (!runs.empty()) p.series.front().label = "each realisation";
  io::write_png(png.string(), p);
}

void write_series(const fs::path& out, const SinkholeCase& c, const EnsembleOutputs& e) {
  double T_max = 0;
  for (const auto& r : e.runs) {
    const double Tc = summary_number(r, "critical_time_s");
    if (!std::isnan(Tc) && !r.rows.empty()) T_max = std::max(T_max, r.col(r.rows.size() - 1, "t_s") / Tc);
  }
  const int steps = static_cast<int>(std::floor(std::min(T_max, 5.0) / 0.01 + 1e-9));  // T every 0.01, to 5 at most
  const std::vector<double> grid = calib::uniform_grid(0.0, 0.01 * steps, steps + 1);
  const char* cols[] = {"z_whole_over_Dt",       "z_front_over_Dt",          "strong_percent",          "lost_mass_kg",
                        "surface_settlement_mm", "strong_percent_gate_zone", "strong_percent_shoulders"};
  std::vector<calib::Band> bands;
  for (const char* col : cols) bands.push_back(series_band(e.runs, col, grid));
  ReplacedFile f(out / "ensemble_series.csv");
  f << "T";
  for (const char* col : cols) f << "," << col << "_mean," << col << "_lo," << col << "_hi," << col << "_n";
  f << "\n";
  for (std::size_t i = 0; i < grid.size(); ++i) {
    f << g6(grid[i]);
    for (const auto& b : bands) f << "," << g6(b.mean[i]) << "," << g6(b.lo[i]) << "," << g6(b.hi[i]) << "," << b.n[i];
    f << "\n";
  }
  f.commit();
  const std::string tag = c.name + ", " + std::to_string(e.runs.size()) + " realisations";
  band_picture(out / "ensemble_z_over_Dt.png", tag + ": height of the settlement zone above the gate", "z / D_t",
               e.runs, "z_whole_over_Dt", grid, 1.0);
  band_picture(out / "ensemble_strong_contacts.png", tag + ": strong contacts (F_n > 2 x mean)", "strong contacts (%)",
               e.runs, "strong_percent", grid, 1.0);
  band_picture(out / "ensemble_strong_contacts_gate_zone.png",
               tag + ": strong contacts above the gate (2B wide, D_t high; F_n > 2 x the domain's mean)",
               "strong contacts (%)", e.runs, "strong_percent_gate_zone", grid, 1.0);
  band_picture(out / "ensemble_lost_mass.png", tag + ": mass lost through the gate", "lost mass (g)", e.runs,
               "lost_mass_kg", grid, 1e3);
}

}  // namespace

std::vector<double> EnsembleOutputs::values(const std::string& measurement) const {
  std::vector<double> v;
  const std::string suffix = "_at_tc";
  const bool at_tc = measurement.size() > suffix.size() &&
                     measurement.compare(measurement.size() - suffix.size(), suffix.size(), suffix) == 0;
  const auto& from_series = series_measure_names();
  const bool series = std::find(from_series.begin(), from_series.end(), measurement) != from_series.end();
  for (const auto& r : runs) {
    if (series) {
      v.push_back(series_measure(r, measurement));
      continue;
    }
    if (!at_tc || r.summary.contains(measurement)) {  // a summary number (max_w_mm_at_tc is one)
      v.push_back(summary_number(r, measurement));
      continue;
    }
    const double Tc = summary_number(r, "critical_time_s");
    const std::string column = measurement.substr(0, measurement.size() - suffix.size());
    v.push_back(std::isnan(Tc) || std::find(r.columns.begin(), r.columns.end(), column) == r.columns.end()
                    ? NAN
                    : at_time(r, column, Tc));
  }
  return v;
}

calib::Estimate EnsembleOutputs::estimate(const std::string& measurement) const {
  return calib::estimate(values(measurement));
}

calib::Band series_band(const std::vector<SinkholeOutputs>& runs, const std::string& column,
                        const std::vector<double>& grid, double scale) {
  std::vector<std::vector<double>> xs, ys;
  normalised_series(runs, column, scale, xs, ys);
  return calib::band_on_grid(xs, ys, grid);
}

bool is_ensemble_dir(const std::string& dir) { return fs::exists(fs::path(dir) / "ensemble.csv"); }

EnsembleOutputs load_ensemble_outputs(const std::string& dir) {
  EnsembleOutputs e;
  e.dir = dir;
  const fs::path csv = fs::path(dir) / "ensemble.csv";
  if (!fs::exists(csv))
    throw InputError(dir + ": no ensemble.csv (written by `demcal run` of a case with [evaluation])");
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::string cell = line.substr(0, line.find(','));
    try {
      e.seeds.push_back(std::stoull(cell));
    } catch (const std::exception&) {
      throw InputError(csv.string() + ", line " + std::to_string(row) + ": '" + cell + "' is not a seed");
    }
    e.runs.push_back(load_sinkhole_outputs((fs::path(dir) / seed_dir(e.seeds.back())).string()));
  }
  if (e.runs.empty()) throw InputError(csv.string() + ": no realisations listed");
  return e;
}

EnsembleOutputs load_case_outputs(const std::string& dir) {
  if (is_ensemble_dir(dir)) return load_ensemble_outputs(dir);
  EnsembleOutputs e;
  e.dir = dir;
  e.runs.push_back(load_sinkhole_outputs(dir));
  e.seeds.push_back(static_cast<std::uint64_t>(e.runs.back().summary["seed"].value_or(0LL)));
  return e;
}

int run_sinkhole_ensemble(const SinkholeCase& c, const CaseRunOptions& o) {
  const fs::path out = o.out_dir.empty() ? fs::path(c.directory) : fs::path(o.out_dir);
  fs::create_directories(out);
  replace_file(out / "config.toml", c.text);
  const calib::Realisations& R = c.realisations;
  if (!o.quiet) {
    report::printf("demcal run: sinkhole case '%s' as an ensemble: ", c.name.c_str());
    if (R.precision)
      report::printf("realisations until the 95 %% interval of %s is within +-%g %% of its mean (%d to %d)\n",
                     R.precision->measurement.c_str(), 100 * R.precision->relative_ci95, R.precision->min_realisations,
                     R.precision->max_realisations);
    else
      report::printf("%zu realisations\n", R.seeds.size());
  }
  if (o.packing_only) {  // every realisation's packing (of a precision rule: the first batch's)
    for (std::size_t k = 0; k < R.first_batch(); ++k)
      run_realisation(k == 0 ? c : with_reused_fit(c, (out / seed_dir(R.seeds[0])).string()), o, R.seeds[k],
                      out / seed_dir(R.seeds[k]), "seed " + std::to_string(R.seeds[k]));
    return 0;
  }
  EnsembleOutputs e;
  e.dir = out.string();
  calib::PrecisionState state = calib::PrecisionState::More;
  for (std::size_t k = 0; k < R.seeds.size(); ++k) {
    if (R.precision && k >= R.first_batch()) {
      state = calib::precision_state(e.values(R.precision->measurement), *R.precision);
      if (state != calib::PrecisionState::More) break;
    }
    const std::string which = std::to_string(k + 1) + (R.precision ? "" : " of " + std::to_string(R.seeds.size())) +
                              " (seed " + std::to_string(R.seeds[k]) + ")";
    run_realisation(k == 0 ? c : with_reused_fit(c, (out / seed_dir(R.seeds[0])).string()), o, R.seeds[k],
                    out / seed_dir(R.seeds[k]), which);
    e.seeds.push_back(R.seeds[k]);
    e.runs.push_back(load_sinkhole_outputs((out / seed_dir(R.seeds[k])).string()));
    if (R.precision && !o.quiet) {
      const calib::Estimate s = e.estimate(R.precision->measurement);
      report::printf("   %s after %zu realisations: %.6g, 95 %% interval [%.6g, %.6g] (+-%.1f %%)\n",
                     R.precision->measurement.c_str(), e.runs.size(), s.mean, s.lo, s.hi,
                     100 * s.relative_half_width());
    }
  }
  std::string rule_text;
  if (R.precision) {
    state = calib::precision_state(e.values(R.precision->measurement), *R.precision);
    rule_text = "precision_measurement = \"" + R.precision->measurement +
                "\"\nprecision_relative_ci95 = " + g6(R.precision->relative_ci95) +
                "\nprecision_min_realisations = " + std::to_string(R.precision->min_realisations) +
                "\nprecision_max_realisations = " + std::to_string(R.precision->max_realisations) + "\nprecision = \"" +
                calib::precision_state_name(state) + "\"  # reached: the interval is within the rule; capped: " +
                "max_realisations ran without reaching it\n";
  }
  const std::vector<std::string> names = measurement_names(e.runs.front());
  write_tables(out, c, e, names, rule_text);
  write_series(out, c, e);
  if (!o.quiet) {
    report::printf("\nensemble of %zu realisations (mean, 95 %% interval of the mean):\n", e.runs.size());
    for (const char* m : {"critical_time_s", "stage2_s", "stage4_s", "void_ratio_core", "lost_mass_kg_at_tc"}) {
      const calib::Estimate s = e.estimate(m);
      report::printf("  %-22s %.6g [%.6g, %.6g]  n = %d\n", m, s.mean, s.lo, s.hi, s.n);
    }
    if (R.precision && state == calib::PrecisionState::Capped)
      report::printf("  the precision rule was not reached: max_realisations = %d ran\n",
                     R.precision->max_realisations);
    report::printf("wrote %s: ensemble.csv, ensemble.toml, ensemble.md, ensemble_series.csv and the ensemble_*.png\n",
                   out.string().c_str());
  }
  return 0;
}

}  // namespace demcal::engine
