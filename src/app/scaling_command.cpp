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
//   [output]   directory
// Each factor runs in <directory>/S<S>/ (resumed if interrupted, skipped if finished). Outputs:
// scaling.md (table), scaling.csv, z_over_Dt.png (all factors), w_Tc_S<S>.png and
// w_difference_S<S>.png (w_S - w_ref at T_c), field difference = normalised RMSE:
//   NRMSE = sqrt(mean over nodes valid in both of (w_S - w_ref)^2) / (max w_ref - min w_ref).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/batch_study.hpp"
#include "app/commands.hpp"
#include "app/output_dir.hpp"
#include "app/sinkhole_case_run.hpp"
#include "app/sinkhole_outputs.hpp"
#include "core/error.hpp"
#include "experiments/sinkhole_trapdoor/sinkhole_case.hpp"
#include "io/plot.hpp"
#include "io/field_reader.hpp"
#include "io/toml_reader.hpp"
#include "version.hpp"
#include "core/replaced_file.hpp"

namespace demcal::app {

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
};

ScalingConfig load_scaling(const std::string& path) {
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

// Runs (or reads back, when finished earlier) the case at each scaling factor.
std::vector<SinkholeOutputs> run_scaled_cases(const ScalingConfig& sc, const std::string& case_text,
                                              const std::string& out, const ScalingOptions& opt) {
  std::vector<SinkholeOutputs> runs;
  for (double s : sc.factors) {
    experiments::SinkholeCase c = experiments::load_sinkhole_case(case_text, sc.case_path);
    for (const auto& [k, v] : sc.set) experiments::set_spec_field(c.spec, k, v);
    c.spec.scale = s;
    if (!std::isnan(sc.packing_initial) && !c.fit.empty())
      c.fit.front().range.initial = std::clamp(sc.packing_initial, c.fit.front().range.lo, c.fit.front().range.hi);
    if (!std::isnan(sc.packing_step)) c.initial_step = sc.packing_step;
    c.name += '_';  // appended in two steps: GCC 12 warns falsely (-Wrestrict) on "_" + temporary
    c.name += factor_tag(s);
    const fs::path dir = fs::path(out) / factor_tag(s);
    if (fs::exists(dir / "summary.toml")) {
      std::printf("\n== S = %g: finished earlier, read from %s\n", s, dir.c_str());
    } else {
      std::printf("\n== S = %g: spheres %.2f-%.2f mm, slab %.2f mm -> %s\n", s, c.spec.dmin() * 1e3,
                  c.spec.dmax() * 1e3, c.spec.thickness() * 1e3, dir.c_str());
      std::fflush(stdout);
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
    runs.push_back(load_sinkhole_outputs(dir.string()));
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
std::string scaling_md_head(const ScalingConfig& sc, const std::string& config, double Dt, double B) {
  std::ostringstream md;
  md << "# Particle scaling: " << fs::path(sc.case_path).filename().string() << " (D_t/B = " << Dt / B << ")\n\n"
     << "Made by `demcal scaling " << config << "` (demcal " << DEMCAL_VERSION << "). The same case at each S: "
     << "spheres 0.6-1.0 mm x S, slab 2.5 d_max thick, the same seed, and the packing fitted to the case's target void "
        "ratio "
     << "at each S (or, without one, prepared with the case's friction). "
     << "Field difference: NRMSE of the vertical displacement w at T_c on the common grid (" << sc.grid
     << " thickness), against S = " << sc.reference
     << ": sqrt(mean (w_S - w_ref)^2) / (max w_ref - min w_ref) over the "
     << "nodes valid in both.\n\n"
     << "| S | spheres (mm) | particles | e core | T_c (ms) | T_c / T_c,ref | NRMSE of w at T_c | max settlement at "
        "T_c (mm) | packing+fit wall | drain wall | total wall |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  return md.str();
}

}  // namespace

int scaling_command(const ScalingOptions& opt) {
  const ScalingConfig sc = load_scaling(opt.config);
  const std::string out = opt.out_dir.empty() ? sc.directory : opt.out_dir;
  const DirectoryLock lock(out);
  const std::string case_text = io::read_config_file(sc.case_path);
  std::printf("demcal %s scaling %s -> %s: case %s at S =", DEMCAL_VERSION, opt.config.c_str(), out.c_str(),
              sc.case_path.c_str());
  for (double s : sc.factors) std::printf(" %g", s);
  std::printf(" (reference %g)\n", sc.reference);
  std::fflush(stdout);

  const std::vector<SinkholeOutputs> runs = run_scaled_cases(sc, case_text, out, opt);

  std::size_t ref = 0;
  for (std::size_t k = 0; k < sc.factors.size(); ++k)
    if (sc.factors[k] == sc.reference) ref = k;
  const double Tc_ref = runs[ref].num("critical_time_s");
  if (std::isnan(Tc_ref))
    throw SimulationError("scaling: the reference run (S = " + std::to_string(sc.reference) + ") has no T_c", 0);
  const GridFrameData wref = read_grid_frame(runs[ref].dir, Tc_ref, sc.grid);

  io::LinePlot zp;
  zp.title = "z / D_t against T = t / T_c for each scaling factor";
  zp.xlabel = "T = t / T_c";
  zp.x_min = 0, zp.x_max = io::kNormalisedTimeWindow;
  zp.ylabel = "z / D_t";
  std::ostringstream md, csv;
  const double Dt = runs[ref].num("soil_height_m"), B = runs[ref].num("gate_width_m");
  md << scaling_md_head(sc, opt.config, Dt, B);
  csv << "scale,particles,void_ratio_core,critical_time_s,tc_ratio,nrmse_w_tc,nodes_compared,max_settlement_mm,packing_"
         "fit_wall_s,drain_wall_s,total_wall_s\n";
  std::printf("\n  S  particles  e core   T_c (ms)  T_c/T_c,ref  NRMSE(w at T_c)  total wall\n");
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const SinkholeOutputs& r = runs[k];
    const double s = sc.factors[k], Tc = r.num("critical_time_s");
    double nrmse = NAN, minw = NAN;
    std::size_t nodes = 0;
    if (!std::isnan(Tc)) {
      FieldDifference fd = field_difference(read_grid_frame(r.dir, Tc, sc.grid), wref);
      nrmse = fd.nrmse, minw = fd.min_w, nodes = fd.nodes;
      io::FieldMap& diff = fd.map;
      char title[200];
      std::snprintf(title, sizeof title, "S = %g minus S = %g: w at T_c (%s thickness)", s, sc.reference,
                    sc.grid.c_str());
      diff.title = title, diff.unit = "dw (mm)", diff.diverging = true;
      if (k != ref) io::write_field_png((fs::path(out) / ("w_difference_" + factor_tag(s) + ".png")).string(), diff);
      for (const char* ext : {".png", ".pdf"}) {  // the run's own picture of the field, both formats
        const fs::path pic = fs::path(r.dir) / ((sc.grid == "front" ? "w_front_Tc" : "w_whole_Tc") + std::string(ext));
        if (fs::exists(pic))
          fs::copy_file(pic, fs::path(out) / ("w_Tc_" + factor_tag(s) + ext), fs::copy_options::overwrite_existing);
      }
      io::PlotSeries z{"S = " + factor_tag(s).substr(1) + " (" + std::to_string(static_cast<long>(r.num("particles"))) +
                           " particles)",
                       {},
                       {},
                       {},
                       true,
                       false};
      for (std::size_t q = 0; q < r.rows.size(); ++q)
        z.x.push_back(r.col(q, "t_s") / Tc),
            z.y.push_back(r.col(q, sc.grid == "front" ? "z_front_over_Dt" : "z_whole_over_Dt"));
      zp.series.push_back(z);
    }
    const double fitw = r.summary["fit_wall_s"] ? r.num("fit_wall_s") : 0.0;
    const double packw = fitw + (r.summary["packing_reused"].value_or(false) ? 0.0 : r.num("packing_wall_s"));
    char row[512];
    std::snprintf(row, sizeof row, "| %g | %.1f-%.1f | %.0f | %.3f | %.1f | %.2f | %s | %.2f | %s | %s | %s |\n", s,
                  0.6 * s, 1.0 * s, r.num("particles"), r.num("void_ratio_core"), Tc * 1e3, Tc / Tc_ref,
                  k == ref ? "(reference)" : (std::isnan(nrmse) ? "-" : (std::to_string(nrmse).substr(0, 5)).c_str()),
                  -minw * 1e3, hms(packw).c_str(), hms(r.num("drain_wall_s")).c_str(),
                  hms(packw + r.num("drain_wall_s")).c_str());
    md << row;
    csv << s << "," << r.num("particles") << "," << r.num("void_ratio_core") << "," << Tc << "," << Tc / Tc_ref << ","
        << (k == ref ? 0.0 : nrmse) << "," << nodes << "," << -minw * 1e3 << "," << packw << ","
        << r.num("drain_wall_s") << "," << packw + r.num("drain_wall_s") << "\n";
    std::printf("  %-2g %9.0f  %.3f  %8.1f  %11.2f  %15s  %s\n", s, r.num("particles"), r.num("void_ratio_core"),
                Tc * 1e3, Tc / Tc_ref,
                k == ref ? "(reference)" : (std::isnan(nrmse) ? "-" : std::to_string(nrmse).substr(0, 5)).c_str(),
                hms(packw + r.num("drain_wall_s")).c_str());
  }
  md << "\nPictures: z_over_Dt.png (all factors), w_Tc_S<S>.png (each field at its T_c), w_difference_S<S>.png "
        "(w_S - w_ref at T_c on the reference grid).\n";
  io::write_png((fs::path(out) / "z_over_Dt.png").string(), zp);
  replace_file(fs::path(out) / "scaling.md", md.str());
  replace_file(fs::path(out) / "scaling.csv", csv.str());
  std::printf("\nwrote %s/scaling.md, scaling.csv, z_over_Dt.png, w_Tc_S*.png, w_difference_S*.png\n", out.c_str());
  return 0;
}

}  // namespace demcal::app
