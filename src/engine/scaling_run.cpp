// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal scaling <config>`: does the particle upscaling change the answer? (section 5.3 of the
// paper). The same sinkhole case run at several particle scaling factors S (the 0.6-1.0 mm sand x S,
// the slab 2.5 d_max thick, each packing fitted to the case's target void ratio), then compared:
// T_c, particle counts, wall times, z/D_t against T, and the vertical-displacement field at T_c on
// the common PIV grid (the grid is set in mm, so every S shares it).
//
// Config:
//   [scaling]  case = "path/to/case.toml" (relative to this file), factors = [4, 3, 2] (run in
//              this order), reference = 3, grid = "whole" | "front", set = { stop_after_tc = 2.0 }
//              (SinkholeSpec fields for every factor), packing_initial = x (optional: the start of
//              the first [[packing.parameter]], e.g. the value the reference fitted), packing_step
//              (the fit's initial step; BOBYQA starts at least one step inside the bounds)
//   [evaluation] the realisations at every factor (io/realisations_reader.hpp: seeds,
//              realisations = N, precision = {...}); default: the case's own [evaluation]
//   [output]   directory
// Each factor runs in <directory>/S<S>/ (resumed if interrupted, skipped if finished). Outputs:
// scaling.md (table), scaling.csv, z_over_Dt.png (all factors), w_Tc_S<S>.png and
// w_difference_S<S>.png (w_S - w_ref at T_c), field difference = normalised RMSE:
//   NRMSE = sqrt(mean over nodes valid in both of (w_S - w_ref)^2) / (max w_ref - min w_ref).
// With several realisations per factor (each factor an ensemble, engine/case_ensemble.hpp) every
// number of the table is a mean with its 95 % interval: T_c / T_c,ref by the delta method
// (calib::ratio); the NRMSE over the pairs (realisation k at S, realisation k at the reference),
// beside the realisation floor: the NRMSE between the reference's own realisations k and k + 1.
// z / D_t is drawn as each factor's mean and band.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "engine/report.hpp"
#include "engine/batch_study.hpp"
#include "engine/runner.hpp"
#include "engine/output_dir.hpp"
#include "engine/case_run.hpp"
#include "engine/case_ensemble.hpp"
#include "engine/case_outputs.hpp"
#include "engine/scaling.hpp"
#include "core/error.hpp"
#include "engine/sinkhole_case.hpp"
#include "io/plot.hpp"
#include "io/field_reader.hpp"
#include "io/realisations_reader.hpp"
#include "io/toml_reader.hpp"
#include "version.hpp"
#include "core/replaced_file.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

struct ScalingConfig {
  std::string source, case_path;
  std::vector<double> factors;
  double reference = 3.0;
  std::string grid = "whole";
  std::map<std::string, double> set;
  double packing_initial = NAN, packing_step = NAN;
  std::string directory = "out/scaling";
  std::optional<calib::Realisations> realisations;  // [evaluation]: replaces the case's own
};

ScalingConfig load_scaling(const std::string& path, const std::string& evaluation_toml = "") {
  const std::string text = io::read_config_file(path);
  toml::table root = io::parse_toml(text, path);
  io::Reader top(root, path);
  ScalingConfig c;
  c.source = path;
  const toml::table* t = top.table("scaling");
  if (!t) top.fail("scaling", "missing: a scaling study needs a [scaling] table");
  io::Reader r(*t, path + " [scaling]");
  c.case_path = r.string("case");
  if (fs::path(c.case_path).is_relative())
    c.case_path = (fs::path(path).parent_path() / c.case_path).lexically_normal().string();
  if (!fs::exists(c.case_path)) r.fail("case", "no file '" + c.case_path + "'");
  c.factors = r.numbers("factors");
  if (c.factors.size() < 2) r.fail("factors", "list at least two scaling factors");
  for (double s : c.factors)
    if (!(s >= 1.0 && s <= 20.0)) r.fail("factors", "every factor must be between 1 and 20");
  c.reference = r.number("reference", 3.0);
  bool has_ref = false;
  for (double s : c.factors) has_ref |= s == c.reference;
  if (!has_ref) r.fail("reference", "must be one of the factors");
  c.grid = r.string("grid", "whole");
  if (c.grid != "whole" && c.grid != "front") r.fail("grid", "expected \"whole\" or \"front\"");
  c.set =
      io::read_set(r, "set", experiments::sinkhole_fields().schema(), experiments::sinkhole_fields().unknown_phrase());
  if (c.set.count("scale")) r.fail("set", "the scale is what the study varies (use factors)");
  c.packing_initial = r.number("packing_initial", NAN);
  c.packing_step = r.number("packing_step", NAN, 0.0);
  r.finish();
  const toml::table* e = top.table("evaluation");
  toml::table replaced;
  std::string where = path + " [evaluation]";
  if (!evaluation_toml.empty()) {  // the campaign's [evaluation] in place of the file's own
    replaced = io::parse_toml(evaluation_toml, "the campaign's [evaluation]");
    e = &replaced, where = "the campaign's [evaluation]";
  }
  if (e) {
    io::Reader er(*e, where);
    const engine::SinkholeCase base = engine::load_sinkhole_case(io::read_config_file(c.case_path), c.case_path);
    c.realisations =
        io::read_realisations(er, base.realisations, base.spec.seed, engine::sinkhole_summary_measurements());
    er.finish();
  }
  if (const toml::table* o = top.table("output")) {
    io::Reader orr(*o, path + " [output]");
    c.directory = orr.string("directory", c.directory);
    orr.finish();
  }
  top.finish();
  return c;
}

std::string factor_tag(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "S%g", s);
  return b;
}

}  // namespace

namespace {

// The case at each factor of the study, with the folder it runs in.
std::vector<ScaledCase> scaled_cases(const ScalingConfig& sc, const std::string& case_text, const std::string& out) {
  std::vector<ScaledCase> cases;
  for (double s : sc.factors) {
    engine::SinkholeCase c = engine::load_sinkhole_case(case_text, sc.case_path);
    for (const auto& [k, v] : sc.set) engine::set_spec_field(c.spec, k, v);
    c.spec.scale = s;
    if (sc.realisations) c.realisations = *sc.realisations;
    if (!std::isnan(sc.packing_initial) && !c.fit.empty())
      c.fit.front().range.initial = std::clamp(sc.packing_initial, c.fit.front().range.lo, c.fit.front().range.hi);
    if (!std::isnan(sc.packing_step)) c.initial_step = sc.packing_step;
    c.name += '_';  // appended in two steps: GCC 12 warns falsely (-Wrestrict) on "_" + temporary
    c.name += factor_tag(s);
    cases.push_back({std::move(c), (fs::path(out) / factor_tag(s)).string(), s});
  }
  return cases;
}

// Runs (or reads back, when finished earlier) the case at each scaling factor: one run, or an
// ensemble of realisations (whose finished realisations are read back).
std::vector<EnsembleOutputs> run_scaled_cases(const ScalingConfig& sc, const std::string& case_text,
                                              const std::string& out, const ScalingOptions& opt) {
  std::vector<EnsembleOutputs> runs;
  for (const ScaledCase& f : scaled_cases(sc, case_text, out)) {
    const engine::SinkholeCase& c = f.c;
    const double s = f.factor;
    const fs::path dir = f.dir;
    if (!c.is_ensemble() && fs::exists(dir / "summary.toml")) {
      report::printf("\n== S = %g: finished earlier, read from %s\n", s, dir.c_str());
    } else {
      report::printf("\n== S = %g: spheres %.2f-%.2f mm, slab %.2f mm -> %s\n", s, c.spec.dmin() * 1e3,
                     c.spec.dmax() * 1e3, c.spec.thickness() * 1e3, dir.c_str());
      CaseRunOptions ro;
      ro.out_dir = dir.string();
      ro.resume = fs::exists(dir / "packing_fit.log.h5") || fs::exists(dir / "packing.h5");
      ro.quiet = opt.quiet;
      ro.threads = opt.threads;
      const int rc = run_sinkhole_case(c, ro);
      if (rc != 0)
        throw SimulationError(
            "scaling: the run at S = " + std::to_string(s) + " ended with status " + std::to_string(rc), 0);
    }
    runs.push_back(load_case_outputs(dir.string()));
  }
  return runs;
}

// The difference of a field from the reference field at the same nodes (the same spacing; origins
// may differ by whole nodes): NRMSE of w, the nodes compared, the largest settlement of g, and the
// difference map (mm) on the reference grid.
struct FieldDifference {
  double nrmse = NAN, min_w = NAN;
  std::size_t nodes = 0;
  io::FieldMap map;
};
FieldDifference field_difference(const GridFrameData& g, const GridFrameData& wref) {
  FieldDifference d;
  double ss = 0, wmin_ref = INFINITY, wmax_ref = -INFINITY;
  io::FieldMap& diff = d.map;
  diff.nx = static_cast<int>(wref.nx), diff.nz = static_cast<int>(wref.nz);
  diff.x0 = wref.x0, diff.z0 = wref.z0, diff.dx = wref.dx, diff.dz = wref.dz;
  diff.values.assign(wref.w.size(), 0.0);
  diff.valid.assign(wref.w.size(), 0);
  d.min_w = 0;
  for (long j = 0; j < g.nz; ++j)
    for (long i = 0; i < g.nx; ++i) {
      const std::size_t a = static_cast<std::size_t>(j * g.nx + i);
      if (!g.valid[a]) continue;
      d.min_w = std::min(d.min_w, g.w[a]);
      const double fi = (g.x(i) - wref.x0) / wref.dx, fj = (g.z(j) - wref.z0) / wref.dz;
      const long ri = std::lround(fi), rj = std::lround(fj);
      if (std::fabs(fi - ri) > 1e-6 || std::fabs(fj - rj) > 1e-6 || ri < 0 || rj < 0 || ri >= wref.nx || rj >= wref.nz)
        continue;
      const std::size_t b = static_cast<std::size_t>(rj * wref.nx + ri);
      if (!wref.valid[b]) continue;
      ss += (g.w[a] - wref.w[b]) * (g.w[a] - wref.w[b]);
      wmin_ref = std::min(wmin_ref, wref.w[b]), wmax_ref = std::max(wmax_ref, wref.w[b]);
      diff.values[b] = (g.w[a] - wref.w[b]) * 1e3;
      diff.valid[b] = 1;
      ++d.nodes;
    }
  if (d.nodes && wmax_ref > wmin_ref) d.nrmse = std::sqrt(ss / static_cast<double>(d.nodes)) / (wmax_ref - wmin_ref);
  return d;
}

// The head of scaling.md: how it was made, the field difference's definition, the table header.
std::string scaling_md_head(const ScalingConfig& sc, const std::string& config, double Dt, double B,
                            std::size_t realisations) {
  std::ostringstream md;
  md << "# Particle scaling: " << fs::path(sc.case_path).filename().string() << " (D_t/B = " << Dt / B << ")\n\n"
     << "Made by `demcal scaling " << config << "` (demcal " << DEMCAL_VERSION << "). The same case at each S: "
     << "spheres 0.6-1.0 mm x S, slab 2.5 d_max thick, the same seed(s), and the packing fitted to the case's target "
        "void "
        "ratio "
     << "at each S (or, without one, prepared with the case's friction). "
     << "Field difference: NRMSE of the vertical displacement w at T_c on the common grid (" << sc.grid
     << " thickness), against S = " << sc.reference
     << ": sqrt(mean (w_S - w_ref)^2) / (max w_ref - min w_ref) over the "
     << "nodes valid in both.";
  if (realisations > 1)
    md << " Each S is an ensemble of " << realisations
       << " realisations (independent packings, seeds in each S<S>/ensemble.csv): every value is the mean with the "
          "95 % interval of the mean in brackets (Student t); T_c / T_c,ref by the delta method with min(n) - 1 "
          "degrees of freedom; the NRMSE is over the pairs (realisation k at S, realisation k at the reference), and "
          "the floor is the NRMSE between the reference's own realisations k and k + 1: an S whose NRMSE interval "
          "lies above the floor's differs from the reference by more than the packings do.";
  md << "\n\n| S | spheres (mm) | particles | e core | T_c (ms) | T_c / T_c,ref | NRMSE of w at T_c | max settlement "
        "at "
        "T_c (mm) | packing+fit wall | drain wall | total wall |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  return md.str();
}

// "m" or "m [lo, hi]" (printf format f for each number).
std::string with_interval(const calib::Estimate& e, const char* f, double scale = 1.0) {
  char a[64], b[64], c[64];
  std::snprintf(a, sizeof a, f, scale * e.mean);
  if (std::isnan(e.lo)) return a;
  std::snprintf(b, sizeof b, f, scale * e.lo), std::snprintf(c, sizeof c, f, scale * e.hi);
  return std::string(a) + " [" + b + ", " + c + "]";
}

// What the table says of one factor (means over its realisations).
struct FactorRow {
  calib::Estimate particles, e_core, Tc, ratio, nrmse, settlement, packing_wall, drain_wall;
  std::size_t nodes = 0;  // nodes compared, first realisations
};

double packing_wall(const SinkholeOutputs& r) {
  const double fitw = r.summary["fit_wall_s"] ? r.num("fit_wall_s") : 0.0;
  return fitw + (r.summary["packing_reused"].value_or(false) ? 0.0 : r.num("packing_wall_s"));
}

GridFrameData frame_at_tc(const SinkholeOutputs& r, const std::string& grid) {
  return read_grid_frame(r.dir, r.num("critical_time_s"), grid);
}

// The factor's row; writes its difference picture (its first realisation against the reference's).
FactorRow factor_row(const EnsembleOutputs& e, const EnsembleOutputs& ref, const calib::Estimate& Tc_ref, bool is_ref,
                     const ScalingConfig& sc, double s, const std::string& out) {
  FactorRow row;
  row.particles = e.estimate("particles"), row.e_core = e.estimate("void_ratio_core");
  row.Tc = e.estimate("critical_time_s"), row.ratio = calib::ratio(row.Tc, Tc_ref);
  std::vector<double> nrmse, settlement, packw, drainw;
  for (std::size_t k = 0; k < e.runs.size(); ++k) {
    const SinkholeOutputs& r = e.runs[k];
    packw.push_back(packing_wall(r)), drainw.push_back(r.num("drain_wall_s"));
    if (std::isnan(r.summary["critical_time_s"].value_or(NAN))) continue;
    const GridFrameData g = frame_at_tc(r, sc.grid);
    if (k < ref.runs.size() && !std::isnan(ref.runs[k].summary["critical_time_s"].value_or(NAN))) {
      FieldDifference fd = field_difference(g, frame_at_tc(ref.runs[k], sc.grid));
      settlement.push_back(-fd.min_w * 1e3);
      if (!is_ref) nrmse.push_back(fd.nrmse);
      if (k == 0) row.nodes = fd.nodes;
      if (k == 0 && !is_ref) {
        char title[200];
        std::snprintf(title, sizeof title, "S = %g minus S = %g: w at T_c (%s thickness)", s, sc.reference,
                      sc.grid.c_str());
        fd.map.title = title, fd.map.unit = "dw (mm)", fd.map.diverging = true;
        io::write_field_png((fs::path(out) / ("w_difference_" + factor_tag(s) + ".png")).string(), fd.map);
      }
    }
    if (k != 0) continue;
    for (const char* ext : {".png", ".pdf"}) {  // the first realisation's picture of the field, both formats
      const fs::path pic = fs::path(r.dir) / ((sc.grid == "front" ? "w_front_Tc" : "w_whole_Tc") + std::string(ext));
      if (fs::exists(pic))
        fs::copy_file(pic, fs::path(out) / ("w_Tc_" + factor_tag(s) + ext), fs::copy_options::overwrite_existing);
    }
  }
  row.nrmse = calib::estimate(nrmse), row.settlement = calib::estimate(settlement);
  row.packing_wall = calib::estimate(packw), row.drain_wall = calib::estimate(drainw);
  return row;
}

// NRMSE between the reference's realisations k + 1 and k: how much the packings alone move the field.
calib::Estimate realisation_floor(const EnsembleOutputs& ref, const std::string& grid) {
  std::vector<double> v;
  for (std::size_t k = 0; k + 1 < ref.runs.size(); ++k) {
    if (std::isnan(ref.runs[k].summary["critical_time_s"].value_or(NAN)) ||
        std::isnan(ref.runs[k + 1].summary["critical_time_s"].value_or(NAN)))
      continue;
    v.push_back(field_difference(frame_at_tc(ref.runs[k + 1], grid), frame_at_tc(ref.runs[k], grid)).nrmse);
  }
  return calib::estimate(v);
}

// Each factor's z / D_t: one line for a single run, the mean and dashed band of an ensemble.
void add_z_series(io::LinePlot& zp, const EnsembleOutputs& e, double s, int colour, const std::string& column) {
  const std::string label = "S = " + factor_tag(s).substr(1) + " (" +
                            std::to_string(static_cast<long>(e.estimate("particles").mean)) + " particles" +
                            (e.runs.size() > 1 ? ", mean of " + std::to_string(e.runs.size()) : "") + ")";
  const calib::Band b = series_band(e.runs, column, calib::uniform_grid(0.0, 2.0 * io::kNormalisedTimeWindow, 301));
  zp.series.push_back({label, b.x, b.mean, {}, true, false, colour});
  if (e.runs.size() < 2) return;
  zp.series.push_back({"", b.x, b.lo, {}, true, false, colour, true});
  zp.series.push_back({"", b.x, b.hi, {}, true, false, colour, true});
}

}  // namespace

std::vector<ScaledCase> scaling_cases(const std::string& config, const std::string& out_dir,
                                      const std::string& evaluation_toml) {
  const ScalingConfig sc = load_scaling(config, evaluation_toml);
  return scaled_cases(sc, io::read_config_file(sc.case_path), out_dir.empty() ? sc.directory : out_dir);
}

int run_scaling(const ScalingOptions& opt) {
  const ScalingConfig sc = load_scaling(opt.config, opt.evaluation_toml);
  const std::string out = opt.out_dir.empty() ? sc.directory : opt.out_dir;
  const DirectoryLock lock(out);
  const std::string case_text = io::read_config_file(sc.case_path);
  report::printf("demcal %s scaling %s -> %s: case %s at S =", DEMCAL_VERSION, opt.config.c_str(), out.c_str(),
                 sc.case_path.c_str());
  for (double s : sc.factors) report::printf(" %g", s);
  report::printf(" (reference %g)\n", sc.reference);

  const std::vector<EnsembleOutputs> runs = run_scaled_cases(sc, case_text, out, opt);
  std::size_t ref = 0, most = 0;
  for (std::size_t k = 0; k < sc.factors.size(); ++k) {
    if (sc.factors[k] == sc.reference) ref = k;
    most = std::max(most, runs[k].runs.size());
  }
  const calib::Estimate Tc_ref = runs[ref].estimate("critical_time_s");
  if (std::isnan(Tc_ref.mean))
    throw SimulationError("scaling: the reference run (S = " + std::to_string(sc.reference) + ") has no T_c", 0);

  io::LinePlot zp;
  zp.title = "z / D_t against T = t / T_c for each scaling factor";
  zp.xlabel = "T = t / T_c";
  zp.x_min = 0, zp.x_max = io::kNormalisedTimeWindow;
  zp.ylabel = "z / D_t";
  std::ostringstream md, csv;
  const SinkholeOutputs& r0 = runs[ref].runs.front();
  md << scaling_md_head(sc, opt.config, r0.num("soil_height_m"), r0.num("gate_width_m"), most);
  csv << "scale,particles,void_ratio_core,critical_time_s,tc_ratio,nrmse_w_tc,nodes_compared,max_settlement_mm,"
         "packing_fit_wall_s,drain_wall_s,total_wall_s,realisations,critical_time_lo_s,critical_time_hi_s,tc_ratio_lo,"
         "tc_ratio_hi,nrmse_lo,nrmse_hi,critical_time_se_s,tc_ratio_se,nrmse_se\n";
  report::printf("\n  S  realisations  particles  e core   T_c (ms)  T_c/T_c,ref  NRMSE(w at T_c)\n");
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const double s = sc.factors[k];
    const FactorRow f = factor_row(runs[k], runs[ref], Tc_ref, k == ref, sc, s, out);
    add_z_series(zp, runs[k], s, static_cast<int>(k), sc.grid == "front" ? "z_front_over_Dt" : "z_whole_over_Dt");
    const std::string nrmse =
        k == ref ? "(reference)" : (std::isnan(f.nrmse.mean) ? "-" : with_interval(f.nrmse, "%.3f"));
    const double packw = f.packing_wall.mean, drainw = f.drain_wall.mean;
    char row[1024];
    std::snprintf(row, sizeof row, "| %g | %.1f-%.1f | %.0f | %s | %s | %s | %s | %s | %s | %s | %s |\n", s, 0.6 * s,
                  1.0 * s, f.particles.mean, with_interval(f.e_core, "%.3f").c_str(),
                  with_interval(f.Tc, "%.1f", 1e3).c_str(), with_interval(f.ratio, "%.2f").c_str(), nrmse.c_str(),
                  with_interval(f.settlement, "%.2f").c_str(), hms(packw).c_str(), hms(drainw).c_str(),
                  hms(packw + drainw).c_str());
    md << row;
    csv << s << "," << f.particles.mean << "," << f.e_core.mean << "," << f.Tc.mean << "," << f.ratio.mean << ","
        << (k == ref ? 0.0 : f.nrmse.mean) << "," << f.nodes << "," << f.settlement.mean << "," << packw << ","
        << drainw << "," << packw + drainw << "," << runs[k].runs.size() << "," << f.Tc.lo << "," << f.Tc.hi << ","
        << f.ratio.lo << "," << f.ratio.hi << "," << f.nrmse.lo << "," << f.nrmse.hi << "," << f.Tc.standard_error
        << "," << f.ratio.standard_error << "," << f.nrmse.standard_error << "\n";
    report::printf("  %-2g %12zu  %9.0f  %s  %s  %s  %s\n", s, runs[k].runs.size(), f.particles.mean,
                   with_interval(f.e_core, "%.3f").c_str(), with_interval(f.Tc, "%.1f", 1e3).c_str(),
                   with_interval(f.ratio, "%.2f").c_str(), nrmse.c_str());
  }
  if (most > 1) {
    const calib::Estimate floor = realisation_floor(runs[ref], sc.grid);
    md << "\nRealisation floor (NRMSE between the reference's realisations k + 1 and k): "
       << with_interval(floor, "%.3f") << ".\n";
    report::printf("  realisation floor of the NRMSE (reference against itself): %s\n",
                   with_interval(floor, "%.3f").c_str());
  }
  md << "\nPictures: z_over_Dt.png (all factors" << (most > 1 ? ", mean and 95 % band" : "")
     << "), w_Tc_S<S>.png (each field at its T_c" << (most > 1 ? ", first realisation" : "")
     << "), w_difference_S<S>.png (w_S - w_ref at T_c on the reference grid" << (most > 1 ? ", first realisations" : "")
     << ").\n";
  io::write_png((fs::path(out) / "z_over_Dt.png").string(), zp);
  replace_file(fs::path(out) / "scaling.md", md.str());
  replace_file(fs::path(out) / "scaling.csv", csv.str());
  report::printf("\nwrote %s/scaling.md, scaling.csv, z_over_Dt.png, w_Tc_S*.png, w_difference_S*.png\n", out.c_str());
  return 0;
}

}  // namespace demcal::engine
