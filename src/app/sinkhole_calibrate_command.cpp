// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal calibrate <case>`: the [calibrate] fit of a sinkhole case to measured PIV fields, with its
// log, table and pictures (the misfit of one candidate is experiments' PivMisfitModel).
#include "app/sinkhole_case_run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/evaluation_log.hpp"
#include "io/piv_import.hpp"
#include "io/plot.hpp"
#include "objectives/piv_field.hpp"
#include "version.hpp"
#include "core/replaced_file.hpp"

namespace demcal::app {

using namespace demcal::experiments;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

int calibrate_sinkhole_case(const SinkholeCase& c, const CaseRunOptions& o) {
  const CalibrateSpec& k = c.calibrate;
  if (!k.present)
    throw InputError(c.source + ": no [calibrate] table: nothing to calibrate (use `demcal run` to run the case)");
  const fs::path out = o.out_dir.empty() ? fs::path(c.directory) : fs::path(o.out_dir);
  fs::create_directories(out);
  const auto t_start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t_start).count(); };
  const PivMisfitModel model(c, o.threads);
  std::printf("demcal %s calibrate %s -> %s\n  objective piv_field (%s) against %zu measured fields at t =",
              DEMCAL_VERSION, c.source.c_str(), out.string().c_str(),
              k.both_components ? "both components" : "vertical component", model.fields());
  for (double t : k.times) std::printf(" %.4g", t);
  std::printf(" s after the gate opened; packing %s (%zu grains); DEM gathered in %.1f mm windows\n", k.packing.c_str(),
              model.packing_particles(), model.window() * 1e3);
  std::printf(
      "  note: every candidate drains this one packing, so the fit assumes the lab's own grain arrangement\n"
      "  (a lab never gives that; for independent packings and an ensemble misfit with its interval, write\n"
      "  the study with [experiment.sinkhole] and a piv_field [[objective]]: experiments/piv_twin/\n"
      "  calibrate_independent.toml)\n");

  std::vector<std::string> names;
  for (const auto& p : k.parameters) names.push_back(p.name);
  const fs::path log_path = out / "calibrate.log.h5";
  io::Hdf5EvaluationLog log(log_path.string(), names, c.text, o.resume && fs::exists(log_path));
  calib::OptimiserSettings os;
  os.algorithm = k.algorithm, os.max_evaluations = k.max_evaluations, os.xtol_abs = k.xtol,
  os.initial_step = k.initial_step;
  auto evaluate = [&](const std::vector<double>& x) { return model(names, x); };
  const calib::CalibrationResult r = calib::calibrate(k.parameters, os, evaluate, log, [&](const calib::Progress& p) {
    std::printf("  %d/%d", p.index, p.max_evaluations);
    for (std::size_t i = 0; i < names.size(); ++i) std::printf(" %s = %.4f", names[i].c_str(), p.evaluation->x[i]);
    std::printf(" -> misfit %.4f%s | best %.4f | %.0f s elapsed\n", p.evaluation->objective,
                p.replayed ? " (from log)" : "", p.best_objective, p.elapsed_seconds);
    std::fflush(stdout);
  });

  // outputs: evaluations.csv, misfit.png, result.toml
  ReplacedFile csv(out / "evaluations.csv");
  csv << "evaluation";
  for (const auto& n : names) csv << ',' << n;
  csv << ",misfit,wall_s\n";
  io::LinePlot plot{"PIV-field misfit of each evaluation", "evaluation", "misfit (normalised RMSE)", {}, {}};
  io::PlotSeries ms{"misfit", {}, {}, {}, true, true};
  int n = 0;
  for (const auto& e : log.evaluations()) {
    csv << ++n;
    for (double v : e.x) csv << ',' << v;
    csv << ',' << e.objective << ',' << e.wall_seconds << '\n';
    ms.x.push_back(n), ms.y.push_back(e.objective);
  }
  csv.commit();
  plot.series = {ms};
  io::write_png((out / "misfit.png").string(), plot);
  if (names.size() == 1) {
    io::LinePlot sp{"Misfit against " + names[0], names[0], "misfit (normalised RMSE)", {}, {}};
    io::PlotSeries pts{"evaluations", {}, {}, {}, false, true};
    for (const auto& e : log.evaluations()) pts.x.push_back(e.x[0]), pts.y.push_back(e.objective);
    sp.series = {pts};
    io::write_png((out / ("misfit_vs_" + names[0] + ".png")).string(), sp);
  }
  ReplacedFile res(out / "result.toml");
  res.precision(8);
  res << "# demcal " << DEMCAL_VERSION << " calibrate " << c.source << "\nevaluations = " << r.evaluations
      << "\nreplayed = " << r.replayed << "\nstop_reason = \"" << r.stop_reason
      << "\"\nbest_misfit = " << r.best_objective << "\nwall_s = " << elapsed()
      << "\npacking = \"given: the fit assumes the lab's own grain arrangement\"\n";
  for (std::size_t i = 0; i < names.size(); ++i) res << names[i] << " = " << r.best_x[i] << "\n";
  res.commit();
  std::printf("calibrate: %d evaluations (%s), best", r.evaluations, r.stop_reason.c_str());
  for (std::size_t i = 0; i < names.size(); ++i) std::printf(" %s = %.4f", names[i].c_str(), r.best_x[i]);
  std::printf(", misfit %.4f; %.0f s; wrote result.toml, evaluations.csv, misfit.png in %s\n", r.best_objective,
              elapsed(), out.string().c_str());
  return 0;
}

}  // namespace demcal::app
