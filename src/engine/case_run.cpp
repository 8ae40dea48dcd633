// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal run <case>` of a sinkhole case (engine/case_run.hpp): the packing fit, the box,
// the drainage with its checkpoints, and every file the case writes (series, fields, networks,
// snapshots, pictures, frames, summary). The experiment itself (preparation, drainage, what is
// measured) is experiments/sinkhole_trapdoor/sinkhole.hpp; this is the app layer that writes it out.
#include "engine/report.hpp"
#include "engine/case_run.hpp"
#include "engine/case_ensemble.hpp"
#include "engine/case_measures.hpp"
#include "engine/evaluator.hpp"
#include "engine/search.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/evaluation_log.hpp"
#include "io/hdf5_file.hpp"
#include "io/paraview.hpp"
#include "io/plot.hpp"
#include "io/snapshot.hpp"
#include "measure/strain.hpp"
#include "piv/image.hpp"
#include "piv/render.hpp"
#include "version.hpp"
#include "core/replaced_file.hpp"

namespace demcal::engine {

using namespace demcal::experiments;
using namespace demcal::engine;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string duration_text(double s) {
  char b[64];
  if (s < 120)
    std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 7200)
    std::snprintf(b, sizeof b, "%.1f min", s / 60);
  else
    std::snprintf(b, sizeof b, "%.1f h", s / 3600);
  return b;
}

void apply(SinkholeSpec& s, const std::vector<PackingFitParameter>& fit, const std::vector<double>& x) {
  for (std::size_t k = 0; k < fit.size(); ++k) {
    set_spec_field(s, fit[k].range.name, x[k]);
    for (const auto& a : fit[k].also) set_spec_field(s, a, x[k]);
  }
}

// Progress of the long stages: one line every 2 s of wall time at most.
struct Ticker {
  bool quiet;
  Clock::time_point last = Clock::now(), start = Clock::now();
  std::int64_t last_step =
      -1;  // the first call only starts the count (the World's step counter carries the earlier stages)
  template <class F>
  void maybe(const World& w, F&& line) {
    if (quiet) return;
    const auto now = Clock::now();
    if (last_step < 0) {
      last = now, last_step = w.step;
      return;
    }
    const double since = std::chrono::duration<double>(now - last).count();
    if (since < 2.0) return;
    const double rate = (w.step - last_step) * static_cast<double>(w.particles.size()) / since;
    line(rate);
    last = now, last_step = w.step;
  }
};

void write_flat(io::H5File& f, const std::string& name, const std::vector<GridFrame>& frames, bool front,
                bool vertical) {
  std::vector<double> v;
  for (const GridFrame& g : frames) {
    const auto& grid = front ? g.front : g.whole;
    const auto& a = vertical ? grid.w : grid.u;
    v.insert(v.end(), a.begin(), a.end());
  }
  f.write(name, v);
}

io::FieldMap field_map(const measure::DisplacementGrid& g, const std::vector<double>& values,
                       const std::vector<unsigned char>& valid, const std::string& title, const std::string& unit,
                       double scale_values, bool diverging) {
  io::FieldMap m;
  m.nx = g.nx, m.nz = g.nz, m.x0 = g.x0, m.z0 = g.z0, m.dx = g.dx, m.dz = g.dz;
  m.values.resize(values.size());
  for (std::size_t k = 0; k < values.size(); ++k) m.values[k] = values[k] * scale_values;
  m.valid = valid, m.title = title, m.unit = unit, m.diverging = diverging;
  return m;
}

std::size_t nearest_frame(const std::vector<GridFrame>& frames, double t) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < frames.size(); ++k)
    if (std::fabs(frames[k].t - t) < std::fabs(frames[best].t - t)) best = k;
  return best;
}

// --- drainage checkpoints: the World (io/checkpoint) + the results so far (drain_partial.h5) ---

std::string exact(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

void save_partial(const std::string& path, const SinkholeResult& r) {
  {
    io::H5File f(path, io::H5File::Mode::Replace);
    const std::size_t n = r.samples.size();
    std::vector<double> v(n);
    auto put = [&](const char* name, auto get) {
      for (std::size_t k = 0; k < n; ++k) v[k] = get(r.samples[k]);
      f.write(std::string("samples/") + name, v);
    };
    put("t", [](const SinkholeSample& p) { return p.t; });
    put("particles", [](const SinkholeSample& p) { return double(p.particles); });
    put("lost", [](const SinkholeSample& p) { return double(p.lost); });
    put("lost_mass", [](const SinkholeSample& p) { return p.lost_mass; });
    put("surface_settlement", [](const SinkholeSample& p) { return p.surface_settlement; });
    put("z_displaced", [](const SinkholeSample& p) { return p.z_displaced; });
    put("z_front", [](const SinkholeSample& p) { return p.z_front; });
    put("surface_centre", [](const SinkholeSample& p) { return p.surface_centre; });
    put("strong_fraction", [](const SinkholeSample& p) { return p.strong_fraction; });
    put("strong_gate_zone", [](const SinkholeSample& p) { return p.strong_gate_zone; });
    put("strong_shoulders", [](const SinkholeSample& p) { return p.strong_shoulders; });
    put("coordination", [](const SinkholeSample& p) { return p.coordination; });
    put("mean_force", [](const SinkholeSample& p) { return p.mean_force; });
    put("contacts", [](const SinkholeSample& p) { return double(p.contacts); });
    put("kinetic_energy", [](const SinkholeSample& p) { return p.kinetic_energy; });
    const auto& g = r.frames.front().whole;
    f.write("frames/geometry", std::vector<double>{double(g.nx), double(g.nz), g.x0, g.z0, g.dx, g.dz});
    std::vector<double> t, fu, fw, wu, ww;
    std::vector<int> fv, wv;
    for (const GridFrame& fr : r.frames) {
      t.push_back(fr.t);
      fu.insert(fu.end(), fr.front.u.begin(), fr.front.u.end()),
          fw.insert(fw.end(), fr.front.w.begin(), fr.front.w.end());
      wu.insert(wu.end(), fr.whole.u.begin(), fr.whole.u.end()),
          ww.insert(ww.end(), fr.whole.w.begin(), fr.whole.w.end());
      fv.insert(fv.end(), fr.front.valid.begin(), fr.front.valid.end());
      wv.insert(wv.end(), fr.whole.valid.begin(), fr.whole.valid.end());
    }
    f.write("frames/t", t), f.write("frames/front_u", fu), f.write("frames/front_w", fw),
        f.write("frames/front_valid", fv);
    f.write("frames/whole_u", wu), f.write("frames/whole_w", ww), f.write("frames/whole_valid", wv);
    std::vector<double> nt, x1, z1, x2, z2, fo;
    std::vector<std::int64_t> count;
    for (const NetworkFrame& nf : r.networks) {
      nt.push_back(nf.t), count.push_back(static_cast<std::int64_t>(nf.force.size()));
      x1.insert(x1.end(), nf.x1.begin(), nf.x1.end()), z1.insert(z1.end(), nf.z1.begin(), nf.z1.end());
      x2.insert(x2.end(), nf.x2.begin(), nf.x2.end()), z2.insert(z2.end(), nf.z2.begin(), nf.z2.end());
      fo.insert(fo.end(), nf.force.begin(), nf.force.end());
    }
    f.write("networks/t", nt), f.write("networks/count", count), f.write("networks/x1", x1), f.write("networks/z1", z1);
    f.write("networks/x2", x2), f.write("networks/z2", z2), f.write("networks/force", fo);
    f.commit();
  }
}

SinkholeResult load_partial(const std::string& path, std::size_t samples, std::size_t networks,
                            const std::string& front_src, const std::string& whole_src) {
  io::H5File f(path, io::H5File::Mode::Read);
  SinkholeResult r;
  auto get = [&](const char* name) { return f.read_doubles(std::string("samples/") + name); };
  const auto t = get("t"), np = get("particles"), lost = get("lost"), lm = get("lost_mass"),
             ss = get("surface_settlement"), zd = get("z_displaced"), zf = get("z_front"), sc = get("surface_centre"),
             sf = get("strong_fraction"), co = get("coordination"), mf = get("mean_force"), ct = get("contacts"),
             ke = get("kinetic_energy");
  // a partial file of a build before the zone shares holds none (they stay NaN)
  const auto zg = f.exists("samples/strong_gate_zone") ? get("strong_gate_zone") : std::vector<double>{},
             zs = f.exists("samples/strong_shoulders") ? get("strong_shoulders") : std::vector<double>{};
  if (t.size() < samples)
    throw InputError(path + ": holds " + std::to_string(t.size()) + " samples, the checkpoint needs " +
                     std::to_string(samples));
  for (std::size_t k = 0; k < samples; ++k) {
    SinkholeSample p;
    p.t = t[k], p.particles = std::size_t(np[k]), p.lost = std::size_t(lost[k]), p.lost_mass = lm[k];
    p.surface_settlement = ss[k], p.z_displaced = zd[k], p.z_front = zf[k], p.surface_centre = sc[k];
    p.strong_fraction = sf[k], p.coordination = co[k], p.mean_force = mf[k], p.contacts = std::size_t(ct[k]);
    p.kinetic_energy = ke[k];
    if (!zg.empty()) p.strong_gate_zone = zg[k], p.strong_shoulders = zs[k];
    r.samples.push_back(p);
  }
  const auto geo = f.read_doubles("frames/geometry");
  const auto ft = f.read_doubles("frames/t"), fu = f.read_doubles("frames/front_u"),
             fw = f.read_doubles("frames/front_w");
  const auto wu = f.read_doubles("frames/whole_u"), ww = f.read_doubles("frames/whole_w");
  const auto fv = f.read_ints("frames/front_valid"), wv = f.read_ints("frames/whole_valid");
  const std::size_t nodes = static_cast<std::size_t>(geo[0] * geo[1]);
  for (std::size_t k = 0; k < samples; ++k) {
    GridFrame fr;
    fr.t = ft[k];
    fr.front = measure::make_displacement_grid(geo[2], geo[3], geo[4], geo[5], int(geo[0]), int(geo[1]));
    fr.whole = fr.front;
    fr.front.source = front_src, fr.whole.source = whole_src;
    for (std::size_t n = 0; n < nodes; ++n) {
      fr.front.u[n] = fu[k * nodes + n], fr.front.w[n] = fw[k * nodes + n], fr.front.valid[n] = fv[k * nodes + n];
      fr.whole.u[n] = wu[k * nodes + n], fr.whole.w[n] = ww[k * nodes + n], fr.whole.valid[n] = wv[k * nodes + n];
    }
    r.frames.push_back(std::move(fr));
  }
  const auto nt = f.read_doubles("networks/t");
  const auto count = f.read_int64s("networks/count");
  const auto x1 = f.read_doubles("networks/x1"), z1 = f.read_doubles("networks/z1"), x2 = f.read_doubles("networks/x2"),
             z2 = f.read_doubles("networks/z2"), fo = f.read_doubles("networks/force");
  std::size_t at = 0;
  for (std::size_t k = 0; k < networks && k < nt.size(); ++k) {
    NetworkFrame nf;
    nf.t = nt[k];
    for (std::int64_t m = 0; m < count[k]; ++m, ++at) {
      nf.x1.push_back(float(x1[at])), nf.z1.push_back(float(z1[at])), nf.x2.push_back(float(x2[at]));
      nf.z2.push_back(float(z2[at])), nf.force.push_back(float(fo[at]));
    }
    r.networks.push_back(std::move(nf));
  }
  return r;
}

}  // namespace

namespace {

// Progress lines unless quiet.
struct Say {
  bool quiet = false;
  template <class... A>
  void operator()(const char* fmt, A... args) const {
    if (!quiet) {
      report::printf(fmt, args...);
    }
  }
};

// The objective of the packing kept in out/packing.h5 by an earlier (interrupted) fit, if the log
// holds the evaluation that made it; infinity otherwise.
double kept_packing_objective(const SinkholeCase& c, const SinkholeSpec& spec, const fs::path& out,
                              const io::Hdf5EvaluationLog& log) {
  double best = INFINITY;
  if (c.column_width == 0.0 && fs::exists(out / "packing.h5") && !log.evaluations().empty()) {
    const std::string kept = engine::keyed_packing_key((out / "packing.h5").string());
    for (const auto& ev : log.evaluations()) {
      SinkholeSpec s = spec;
      apply(s, c.fit, ev.x);
      if (packing_key(s) == kept) best = std::min(best, ev.objective);
    }
  }
  return best;
}

// One evaluation of the packing fit: a packing at x, its core void ratio; on the full box, the best
// so far is kept as out/packing.h5.
calib::Evaluation packing_fit_evaluation(const SinkholeCase& c, const CaseRunOptions& o, const SinkholeSpec& spec,
                                         const fs::path& out, const std::vector<double>& x, double& best_objective) {
  SinkholeSpec s = spec;
  apply(s, c.fit, x);
  PackingReport rep;
  Ticker tick{o.quiet};
  const auto t0 = Clock::now();
  World w_fit = prepare_packing(s, &rep, c.column_width, [&](const std::string& stage, const World& w) {
    tick.maybe(w, [&](double rate) {
      report::printf("    [fit packing: %s] t = %.3f s, %zu grains, rms speed %.2e m/s, %.1f M particle-steps/s\n",
                     stage.c_str(), w.time, w.particles.size(), rms_speed(w), rate / 1e6);
    });
  });
  calib::Evaluation e;
  e.x = x;
  e.seeds = {s.seed};
  e.values = {rep.core.void_ratio};
  e.objective = (rep.core.void_ratio - c.target_void_ratio) * (rep.core.void_ratio - c.target_void_ratio);
  e.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (c.column_width == 0.0 && !(e.objective >= best_objective)) {  // keep the best box
    best_objective = e.objective;
    engine::write_keyed_packing((out / "packing.h5").string(), w_fit, packing_key(s), c.text, e.wall_seconds);
  }
  return e;
}

// The [packing] fit of a case (when it has a target void ratio): sets the fitted inputs in `spec`
// and returns the summary.toml lines and the fit's wall time. The best box is kept as packing.h5.
struct FitOutcome {
  std::string summary;
  double seconds = 0.0;
};
FitOutcome fit_case_packing(const SinkholeCase& c, const CaseRunOptions& o, SinkholeSpec& spec, const fs::path& out,
                            const Say& say) {
  std::ostringstream fit_summary;
  double fit_seconds = 0.0;
  if (!std::isnan(c.target_void_ratio)) {
    const auto t_fit = Clock::now();
    std::vector<calib::Parameter> params;
    std::vector<std::string> names;
    for (const auto& p : c.fit) params.push_back(p.range), names.push_back(p.range.name);
    const fs::path log_path = out / "packing_fit.log.h5";
    if (o.resume && !fs::exists(log_path))
      say("--resume: no packing-fit log in %s yet; starting the fit\n", out.string().c_str());
    io::Hdf5EvaluationLog log(log_path.string(), names, c.text, o.resume && fs::exists(log_path));
    say("packing fit: target void ratio %.3f +- %.3f by %s over", c.target_void_ratio, c.tolerance,
        c.algorithm.c_str());
    for (const auto& p : c.fit) say(" %s in [%g, %g]", p.range.name.c_str(), p.range.lo, p.range.hi);
    say(", on %s (log %s)\n",
        c.column_width > 0
            ? ("a periodic column " + std::to_string(c.column_width * 1e3).substr(0, 5) + " mm wide").c_str()
            : "the full box",
        log.path().c_str());
    // the packing kept by an earlier (interrupted) fit counts as the best so far
    double best_fit_objective = kept_packing_objective(c, spec, out, log);
    calib::OptimiserSettings os;
    os.algorithm = c.algorithm;
    os.max_evaluations = c.max_evaluations;
    os.xtol_abs = c.xtol;
    os.initial_step = c.initial_step;
    os.stop_when = [&](const calib::Evaluation& e) -> std::string {
      if (!e.failed && !e.values.empty() && std::fabs(e.values[0] - c.target_void_ratio) <= c.tolerance)
        return "the void ratio is within tolerance of the target";
      return "";
    };
    os.residual = [&](const calib::Evaluation& e) {
      return e.values.empty() ? NAN : e.values[0] - c.target_void_ratio;
    };
    auto objective = [&](const std::vector<double>& x) {
      return packing_fit_evaluation(c, o, spec, out, x, best_fit_objective);
    };
    const calib::CalibrationResult r =
        engine::search(params, {os}, objective, log, [&](const calib::Progress& p) {
          std::string xs;
          for (std::size_t k = 0; k < names.size(); ++k)
            xs += names[k] + " = " + std::to_string(p.evaluation->x[k]).substr(0, 6) + " ";
          say("  fit %d/%d %s-> e = %.4f (target %.3f)%s, %s elapsed\n", p.index, p.max_evaluations, xs.c_str(),
              p.evaluation->values.empty() ? NAN : p.evaluation->values[0], c.target_void_ratio,
              p.replayed ? " (from log)" : "", duration_text(p.elapsed_seconds).c_str());
        }).result;
    apply(spec, c.fit, r.best_x);
    fit_seconds = std::chrono::duration<double>(Clock::now() - t_fit).count();
    double e_best = NAN;
    for (const auto& ev : log.evaluations())
      if (ev.x == r.best_x && !ev.values.empty()) e_best = ev.values[0];
    const bool reached = std::fabs(e_best - c.target_void_ratio) <= c.tolerance;
    say("packing fit: %s after %d evaluations (%s): ", reached ? "reached" : "NOT reached", r.evaluations,
        r.stop_reason.c_str());
    for (std::size_t k = 0; k < names.size(); ++k) say("%s = %.4f ", names[k].c_str(), r.best_x[k]);
    say("-> e = %.4f%s\n", e_best, c.column_width > 0 ? " on the column" : " on the box");
    if (!reached)
      say("  note: the closest void ratio found, %.4f, misses the target %.3f by more than %.3f; the box is prepared "
          "with the closest parameters\n",
          e_best, c.target_void_ratio, c.tolerance);
    fit_summary << "fit_reached = " << (reached ? "true" : "false") << "\nfit_evaluations = " << r.evaluations
                << "\nfit_stop_reason = \"" << r.stop_reason << "\"\nfit_void_ratio = " << e_best << "\nfit_on = \""
                << (c.column_width > 0 ? "column" : "box") << "\""
                << "\nfit_wall_s = " << fit_seconds << "\n";
    for (std::size_t k = 0; k < names.size(); ++k) fit_summary << "fitted_" << names[k] << " = " << r.best_x[k] << "\n";
  }

  return {fit_summary.str(), fit_seconds};
}

// The case's box: packing.h5 when it was made with the same preparation inputs, else a new one
// (written there).
struct CaseBox {
  World packing;
  double seconds = 0.0;
  bool reused = false;
};
CaseBox case_box(const SinkholeCase& c, const CaseRunOptions& o, const SinkholeSpec& spec, const fs::path& out,
                 const Say& say, const std::function<double()>& elapsed) {
  const fs::path packing_path = out / "packing.h5";
  const auto make = [&] {
    Ticker tick{o.quiet};
    say("packing: generating the box in layers of %.0f mm (prep friction %.3f, rolling %.3f, compaction %s)\n",
        spec.layer_height * 1e3, spec.prep_friction, spec.prep_rolling_friction, spec.compaction.c_str());
    return prepare_packing(spec, nullptr, 0.0, [&](const std::string& stage, const World& w) {
      tick.maybe(w, [&](double rate) {
        report::printf(
            "  [packing: %s] t = %.3f s, %zu grains, rms speed %.2e m/s, %.1f M particle-steps/s, %s elapsed\n",
            stage.c_str(), w.time, w.particles.size(), rms_speed(w), rate / 1e6, duration_text(elapsed()).c_str());
      });
    });
  };
  const bool had_file = fs::exists(packing_path);
  engine::KeptPacking kept = engine::keep_packing(packing_path.string(), packing_key(spec), make, c.text, true);
  if (kept.reused)
    say("packing: re-used %s (same preparation inputs; made in %s)\n", packing_path.string().c_str(),
        duration_text(kept.packing.made_seconds).c_str());
  else if (had_file)
    say("packing: %s\n", kept.note.c_str());
  return {std::move(kept.packing.world), kept.packing.made_seconds, kept.reused};
}

// fields.h5 (every observed frame's grids, the strains at the strain times) and the ParaView series.
void write_case_fields(const fs::path& out, const SinkholeSpec& spec, const SinkholeResult& res, double Tc) {
  {  // for ParaView: every observed frame as a structured grid, with its strains (io/paraview.hpp)
    io::GridSeriesWriter whole((out / "fields_whole").string(), false), front((out / "fields_front").string(), false);
    for (const auto& fr : res.frames) {
      whole.write(fr.t, fr.whole, io::strain_node_fields(measure::strain_field(fr.whole)));
      front.write(fr.t, fr.front, io::strain_node_fields(measure::strain_field(fr.front)));
    }
    whole.finish(), front.finish();
  }
  {
    io::H5File f((out / "fields.h5").string(), io::H5File::Mode::Replace);
    const auto& g0 = res.frames.front().whole;
    f.create_group("grid");
    f.set_attr("grid", "nx", static_cast<std::int64_t>(g0.nx));
    f.set_attr("grid", "nz", static_cast<std::int64_t>(g0.nz));
    f.set_attr("grid", "x0_m", g0.x0), f.set_attr("grid", "z0_m", g0.z0);
    f.set_attr("grid", "dx_m", g0.dx), f.set_attr("grid", "dz_m", g0.dz);
    f.set_attr("grid", "subset_m", spec.subset);
    f.set_attr(
        "grid", "layout",
        std::string("frames x nz x nx, row-major, j = 0 the lowest row; u horizontal, w vertical (m), "
                    "displacement since the gate opened, mean over grains whose reference centre lies in the subset"));
    std::vector<double> t;
    std::vector<int> vf, vw;
    for (const auto& fr : res.frames) {
      t.push_back(fr.t);
      vf.insert(vf.end(), fr.front.valid.begin(), fr.front.valid.end());
      vw.insert(vw.end(), fr.whole.valid.begin(), fr.whole.valid.end());
    }
    f.write("frames/t_s", t);
    write_flat(f, "frames/front_u", res.frames, true, false);
    write_flat(f, "frames/front_w", res.frames, true, true);
    f.write("frames/front_valid", vf);
    write_flat(f, "frames/whole_u", res.frames, false, false);
    write_flat(f, "frames/whole_w", res.frames, false, true);
    f.write("frames/whole_valid", vw);
    f.set_attr("frames", "critical_time_s", Tc);
    if (!std::isnan(Tc))
      for (double T : spec.strain_times) {
        const auto& fr = res.frames[nearest_frame(res.frames, T * Tc)];
        char grp[64];
        std::snprintf(grp, sizeof grp, "strain/T_%.2f", T);
        for (int front = 0; front < 2; ++front) {
          const measure::StrainField sf = measure::strain_field(front ? fr.front : fr.whole);
          const std::string g = std::string(grp) + (front ? "/front" : "/whole");
          f.write(g + "/volumetric", sf.volumetric);
          f.write(g + "/max_shear", sf.max_shear);
          f.write(g + "/exx", sf.exx), f.write(g + "/ezz", sf.ezz), f.write(g + "/exz", sf.exz);
          f.write(g + "/valid", std::vector<int>(sf.valid.begin(), sf.valid.end()));
          f.set_attr(g, "t_s", fr.t);
        }
      }
    f.commit();
  }
}

// The case's pictures (fields at T_c, strains, z/D_t, strong contacts, lost mass, contact networks
// with networks.h5).
// The maps at T_c: vertical displacement (whole thickness, front layer) and the strains at the
// case's strain times.
void write_case_maps(const fs::path& out, const std::string& tag, const SinkholeSpec& spec, const SinkholeResult& res,
                     double Tc) {
  auto png = [&](const std::string& name) { return (out / name).string(); };
  const auto& fr = res.frames[nearest_frame(res.frames, Tc)];
  char title[200];
  for (int front = 0; front < 2; ++front) {
    const auto& g = front ? fr.front : fr.whole;
    std::snprintf(title, sizeof title, "%s: vertical displacement at T_c = %.1f ms (%s)", tag.c_str(), fr.t * 1e3,
                  front ? (spec.periodic_y ? "whole thickness = camera view" : "front layer, as the camera sees it")
                        : "whole thickness");
    io::write_field_png(png(front ? "w_front_Tc.png" : "w_whole_Tc.png"),
                        field_map(g, g.w, g.valid, title, "w (mm)", 1e3, false));
  }
  for (double T : spec.strain_times) {
    const auto& fs_ = res.frames[nearest_frame(res.frames, T * Tc)];
    const measure::StrainField sf = measure::strain_field(fs_.front);
    char name[64];
    std::snprintf(title, sizeof title, "%s: volumetric strain at T = %.2f (t = %.1f ms), + dilation", tag.c_str(), T,
                  fs_.t * 1e3);
    std::snprintf(name, sizeof name, "strain_volumetric_T%.2f.png", T);
    io::write_field_png(png(name), field_map(fs_.front, sf.volumetric, sf.valid, title, "e_v (%)", 100, true));
    std::snprintf(title, sizeof title, "%s: max shear strain at T = %.2f (t = %.1f ms)", tag.c_str(), T, fs_.t * 1e3);
    std::snprintf(name, sizeof name, "strain_shear_T%.2f.png", T);
    io::write_field_png(png(name), field_map(fs_.front, sf.max_shear, sf.valid, title, "gamma (%)", 100, false));
  }
}

// The time series: the settlement zone's height, the strong contacts, the lost mass.
void write_case_series(const fs::path& out, const std::string& tag, const SinkholeSpec& spec, const SinkholeResult& res,
                       double Tc) {
  auto png = [&](const std::string& name) { return (out / name).string(); };
  io::LinePlot z{tag + ": height of the 1.2 mm settlement zone above the gate",
                 std::isnan(Tc) ? "t (s)" : "T = t / T_c",
                 "z / D_t",
                 {},
                 {}};
  io::PlotSeries zw{"whole thickness", {}, {}, {}, true, false}, zf{"front layer", {}, {}, {}, true, false};
  if (!std::isnan(Tc)) z.x_min = 0, z.x_max = io::kNormalisedTimeWindow;
  io::LinePlot sc{tag + ": strong contacts (F_n > 2 x mean)", z.xlabel, "strong contacts (%)", {}, {}};
  sc.x_min = z.x_min, sc.x_max = z.x_max;
  io::PlotSeries ss{"strong contacts", {}, {}, {}, true, false};
  io::LinePlot lm{tag + ": mass lost through the gate", "t (s)", "lost mass (g)", {}, {}};
  io::PlotSeries ls{"lost mass", {}, {}, {}, true, false};
  for (const auto& p : res.samples) {
    const double x = std::isnan(Tc) ? p.t : p.t / Tc;
    zw.x.push_back(x), zw.y.push_back(p.z_displaced / spec.soil_height);
    zf.x.push_back(x), zf.y.push_back(p.z_front / spec.soil_height);
    ss.x.push_back(x), ss.y.push_back(100 * p.strong_fraction);
    ls.x.push_back(p.t), ls.y.push_back(p.lost_mass * 1e3);
  }
  z.series = {zw};
  if (!spec.periodic_y) z.series.push_back(zf);
  sc.series = {ss}, lm.series = {ls};
  io::write_png(png("z_over_Dt.png"), z);
  io::write_png(png("strong_contacts.png"), sc);
  io::write_png(png("lost_mass.png"), lm);
}

// The contact networks nearest each stage transition: pictures and networks.h5.
void write_case_networks(const fs::path& out, const std::string& tag, const SinkholeSpec& spec,
                         const SinkholeResult& res) {
  auto png = [&](const std::string& name) { return (out / name).string(); };
  const double phase_t[3] = {res.stages.stage2, res.stages.stage3, res.stages.stage4};
  io::H5File f((out / "networks.h5").string(), io::H5File::Mode::Replace);
  for (int ph = 0; ph < 3; ++ph) {
    if (std::isnan(phase_t[ph]) || res.networks.empty()) continue;
    std::size_t best = 0;
    for (std::size_t k = 1; k < res.networks.size(); ++k)
      if (std::fabs(res.networks[k].t - phase_t[ph]) < std::fabs(res.networks[best].t - phase_t[ph])) best = k;
    const NetworkFrame& nf = res.networks[best];
    io::NetworkPicture np;
    auto d = [](const std::vector<float>& v) { return std::vector<double>(v.begin(), v.end()); };
    np.x1 = d(nf.x1), np.z1 = d(nf.z1), np.x2 = d(nf.x2), np.z2 = d(nf.z2), np.force = d(nf.force);
    np.x_lo = -0.5 * spec.width, np.x_hi = 0.5 * spec.width, np.z_lo = 0, np.z_hi = spec.soil_height + spec.dmax();
    char title[160];
    std::snprintf(title, sizeof title, "%s: contact forces, transition %d-%d, t = %.1f ms", tag.c_str(), ph + 1, ph + 2,
                  nf.t * 1e3);
    np.title = title;
    char name[64];
    std::snprintf(name, sizeof name, "network_stage%d-%d.png", ph + 1, ph + 2);
    io::write_network_png(png(name), np);
    const std::string g = "transition_" + std::to_string(ph + 1) + "-" + std::to_string(ph + 2);
    f.write(g + "/x1_m", np.x1), f.write(g + "/z1_m", np.z1), f.write(g + "/x2_m", np.x2), f.write(g + "/z2_m", np.z2);
    f.write(g + "/normal_force_N", np.force);
    f.set_attr(g, "t_s", nf.t);
  }
  f.commit();
}

void write_case_pictures(const fs::path& out, const SinkholeCase& c, const SinkholeSpec& spec,
                         const SinkholeResult& res, double Tc) {
  if (!std::isnan(Tc)) write_case_maps(out, c.name, spec, res, Tc);
  write_case_series(out, c.name, spec, res, Tc);
  write_case_networks(out, c.name, spec, res);
}

}  // namespace

namespace {

// packing_summary.toml: the packing and its fit, written before the drainage (all --packing-only writes).
void write_packing_summary(const fs::path& out, const SinkholeCase& c, const SinkholeSpec& spec,
                           const PackingReport& pr, const std::string& fit_summary, double packing_seconds) {
  ReplacedFile ps(out / "packing_summary.toml");
  ps.precision(6);
  ps << "# demcal " << DEMCAL_VERSION << ": packing of sinkhole case " << c.name << " (" << c.source << ")\n"
     << "case = \"" << c.name << "\"\nperiodic_y = " << (spec.periodic_y ? "true" : "false") << "\ncompaction = \""
     << spec.compaction << "\"\nprep_friction = " << spec.prep_friction
     << "\nprep_rolling_friction = " << spec.prep_rolling_friction << "\nparticles = " << pr.particles
     << "\nvoid_ratio_core = " << pr.core.void_ratio << "\nvoid_ratio_whole_layer = " << pr.whole.void_ratio
     << "\nvoid_clearance_y = " << spec.void_clearance_y << "\nsurface_height_m = " << pr.surface_height
     << "\npacking_simulated_s = " << pr.simulated_time << "\n"
     << fit_summary << "packing_wall_s = " << packing_seconds << "\n";
  ps.commit();
}

// The interrupted drainage of `key` to continue (--resume), or null when there is none (or it
// belongs to another packing: said).
std::unique_ptr<DrainResume> read_drain_resume(const fs::path& dck, const fs::path& dpart, const std::string& key,
                                               const std::string& front_src, const Say& say) {
  if (!fs::exists(dck) || !fs::exists(dpart)) return nullptr;
  io::CheckpointMeta meta;
  for (const char* k :
       {"packing_key", "t0", "lost0", "surface_height", "next_network", "samples", "networks", "initial_particles"})
    meta.extra[k] = "";
  World w = io::read_checkpoint(dck.string(), &meta);
  if (meta.extra["packing_key"] != key) {
    say("drain: %s belongs to another packing; draining afresh\n", dck.string().c_str());
    return nullptr;
  }
  auto resume = std::make_unique<DrainResume>();
  resume->world = std::move(w);
  resume->state = {std::stod(meta.extra["t0"]), std::stoul(meta.extra["lost0"]),
                   std::stod(meta.extra["surface_height"]), std::stod(meta.extra["next_network"])};
  resume->partial = load_partial(dpart.string(), std::stoul(meta.extra["samples"]), std::stoul(meta.extra["networks"]),
                                 front_src, "DEM whole thickness");
  resume->partial.initial_particles = std::stoul(meta.extra["initial_particles"]);
  say("drain: resuming from %s at t = %.4f s after the gate opened (%zu observations kept)\n", dck.string().c_str(),
      resume->world.time - resume->state.t0, resume->partial.samples.size());
  return resume;
}

// Renders the case's [render] frames that are due at observation `p` (frames/frame_NNN.png and
// frames/times.csv); `next_frame` is the first not yet rendered.
void render_due_frames(const fs::path& out, const SinkholeCase& c, const SinkholeSpec& spec, const World& w,
                       const SinkholeSample& p, std::size_t& next_frame) {
  while (next_frame < c.render.times.size() && p.t >= c.render.times[next_frame] - 0.5 * spec.observe_interval) {
    piv::RenderView view;
    view.x0 = std::isnan(c.render.x0) ? -0.5 * spec.width : c.render.x0;
    view.x1 = std::isnan(c.render.x1) ? 0.5 * spec.width : c.render.x1;
    view.z0 = std::isnan(c.render.z0) ? 0.0 : c.render.z0;
    view.z1 = std::isnan(c.render.z1) ? spec.soil_height + spec.dmax() : c.render.z1;
    view.px_per_m = c.render.px_per_m;
    char name[64];
    std::snprintf(name, sizeof name, "frame_%03zu.png", next_frame);
    piv::save_image_png((out / "frames" / name).string(),
                        piv::render_front_view(w.particles.x, w.particles.radius, w.particles.id, view));
    std::ofstream(out / "frames" / "times.csv", next_frame == 0 ? std::ios::trunc : std::ios::app)
        << (next_frame == 0 ? "frame,t_after_gate_s,x0_m,x1_m,z0_m,z1_m,px_per_m\n" : "") << name << ',' << p.t << ','
        << view.x0 << ',' << view.x1 << ',' << view.z0 << ',' << view.z1 << ',' << view.px_per_m << '\n';
    ++next_frame;
  }
}

// summary.toml of a drained case.
void write_case_summary(const fs::path& out, const SinkholeCase& c, const SinkholeSpec& spec, const PackingReport& pr,
                        const std::string& fit_summary, const SinkholeResult& res, double packing_seconds, bool reused,
                        double drain_seconds, double rate, double total_seconds) {
  const auto& last = res.samples.back();
  const double Tc = res.critical_time;
  ReplacedFile sm(out / "summary.toml");
  sm.precision(6);
  sm << "# demcal " << DEMCAL_VERSION << ": sinkhole case " << c.name << " (" << c.source << ")\n"
     << "case = \"" << c.name << "\"\ncode_version = \"" << DEMCAL_VERSION << "\"\n"
     << "soil_height_m = " << spec.soil_height << "\ngate_width_m = " << spec.gate_width << "\nscale = " << spec.scale
     << "\nperiodic_y = " << (spec.periodic_y ? "true" : "false") << "\nthickness_m = " << spec.thickness()
     << "\nparticles = " << pr.particles << "\nvoid_ratio_core = " << pr.core.void_ratio
     << "\nvoid_ratio_whole_layer = " << pr.whole.void_ratio << "\nsurface_height_m = " << pr.surface_height;
  if (!std::isnan(c.target_void_ratio)) sm << "\ntarget_void_ratio = " << c.target_void_ratio;
  sm << "\nprep_friction = " << spec.prep_friction << "\nprep_rolling_friction = " << spec.prep_rolling_friction << "\n"
     << fit_summary << "critical_time_s = " << Tc << "\nstage2_s = " << res.stages.stage2
     << "\nstage3_s = " << res.stages.stage3 << "\nstage4_s = " << res.stages.stage4
     << "\ndrain_simulated_s = " << last.t << "\nlost_particles = " << last.lost
     << "\nlost_mass_kg = " << last.lost_mass << "\npacking_wall_s = " << packing_seconds
     << "\npacking_simulated_s = " << pr.simulated_time << "\npacking_reused = " << (reused ? "true" : "false")
     << "\ndrain_wall_s = " << drain_seconds << "\ndrain_particle_steps_per_s = " << rate
     << "\ntotal_wall_s = " << total_seconds << "\nthreads = " << spec.threads << "\nseed = " << spec.seed << "\n";
  sm << "# the settled zone (-w >= " << spec.threshold * 1e3 << " mm) and the strain zone (|e_v| >= 1 %) of the\n"
     << "# whole-thickness field (engine/case_measures.hpp)\n";
  for (const auto& [k, v] : field_measures(spec, res.frames, Tc)) sm << k << " = " << v << "\n";
  sm.commit();
}

// The drainage of a case's packing with its outputs: series.csv row by row, snapshots every 20 ms,
// drainage checkpoints every checkpoint_interval (--resume continues an interrupted drainage), the
// [render] frames, and a progress line.
class CaseDrainage {
 public:
  CaseDrainage(const SinkholeCase& c, const CaseRunOptions& o, const SinkholeSpec& spec, const fs::path& out,
               const Say& say, std::function<double()> elapsed)
      : c_(c), o_(o), spec_(spec), out_(out), say_(say), elapsed_(std::move(elapsed)), tick_{o.quiet} {}

  // Drains `packing` (or resumes the drainage of it); the result and its wall time.
  SinkholeResult run(const World& packing, const std::string& key, double& drain_seconds) {
    key_ = key;
    const std::string front_src =
        "DEM front layer (gap to the front face < " + std::to_string(spec_.front_gap) + " d_min)";
    std::unique_ptr<DrainResume> resume = o_.resume ? read_drain_resume(dck(), dpart(), key, front_src, say_) : nullptr;
    io::SnapshotWriter snaps((out_ / "snapshots").string(), true, resume != nullptr,
                             resume ? resume->world.time : std::numeric_limits<double>::infinity());
    if (!resume) snaps.write(packing);
    open_series(resume.get());
    DrainOptions dopt;
    dopt.checkpoint_due = [this] {
      return std::chrono::duration<double>(Clock::now() - last_ckpt_).count() >= c_.checkpoint_interval;
    };
    dopt.on_checkpoint = [this](const World& w, const SinkholeResult& partial, const DrainState& ds) {
      checkpoint(w, partial, ds);
    };
    dopt.on_sample = [this](const SinkholeSample& p) { on_sample(p); };
    t_open_ = packing.time;
    dopt.progress = [this](const std::string&, const World& w) { progress(w); };
    if (resume)
      while (next_frame_ < c_.render.times.size() &&
             resume->partial.samples.back().t >= c_.render.times[next_frame_] - 0.5 * spec_.observe_interval)
        ++next_frame_;
    if (!c_.render.times.empty()) {
      fs::create_directories(out_ / "frames");
      dopt.on_observe = [this](const World& w, const SinkholeSample& p) {
        render_due_frames(out_, c_, spec_, w, p, next_frame_);
      };
    }
    dopt.snapshot_interval = 0.02;
    dopt.on_snapshot = [&snaps](const World& w) { snaps.write(w); };
    say_(
        "drain: gate of %.0f mm open at t = 0; observing every %.1f ms (grid %g mm subsets every %g mm), until the "
        "channel is open + %.0f ms or %.2f s\n",
        spec_.gate_width * 1e3, spec_.observe_interval * 1e3, spec_.subset * 1e3, spec_.spacing * 1e3,
        spec_.after_open * 1e3, spec_.max_drain_time);
    const auto t_drain = Clock::now();
    SinkholeResult res = run_drainage(spec_, resume ? World{} : packing, dopt, resume.get());  // no copy when resuming
    fs::remove(dck()), fs::remove(dpart());  // done: a later --resume starts from the packing
    drain_seconds = std::chrono::duration<double>(Clock::now() - t_drain).count();
    snaps.write(res.final_state);
    series_.close();
    return res;
  }

 private:
  fs::path dck() const { return out_ / "drain_checkpoint.h5"; }
  fs::path dpart() const { return out_ / "drain_partial.h5"; }

  void open_series(const DrainResume* resume) {
    series_.open(out_ / "series.csv");
    series_.precision(8);
    series_ << "t_s,particles,lost,lost_mass_kg,surface_settlement_mm,z_whole_over_Dt,z_front_over_Dt,surface_centre_"
               "mm,strong_percent,coordination,mean_force_N,contacts,kinetic_energy_J,strong_percent_gate_zone,strong_"
               "percent_shoulders\n";
    if (resume)
      for (const SinkholeSample& p : resume->partial.samples) {
        write_row(p);
        if (std::isnan(tc_seen_) && p.surface_settlement >= spec_.threshold) tc_seen_ = p.t;
      }
  }

  void write_row(const SinkholeSample& p) {
    series_ << p.t << ',' << p.particles << ',' << p.lost << ',' << p.lost_mass << ',' << p.surface_settlement * 1e3
            << ',' << p.z_displaced / spec_.soil_height << ',' << p.z_front / spec_.soil_height << ','
            << p.surface_centre * 1e3 << ',' << 100 * p.strong_fraction << ',' << p.coordination << ',' << p.mean_force
            << ',' << p.contacts << ',' << p.kinetic_energy << ',' << 100 * p.strong_gate_zone << ','
            << 100 * p.strong_shoulders << '\n';
  }

  void on_sample(const SinkholeSample& p) {
    write_row(p);
    lost_now_ = p.lost;
    if (std::isnan(tc_seen_) && p.surface_settlement >= spec_.threshold) {
      tc_seen_ = p.t;
      say_("  critical stage: the surface above the gate has settled %.2f mm at t = %.4f s after the gate opened\n",
           spec_.threshold * 1e3, p.t);
    }
  }

  void checkpoint(const World& w, const SinkholeResult& partial, const DrainState& ds) {
    save_partial(dpart().string(), partial);
    io::write_checkpoint(dck().string(), w,
                         {c_.text,
                          {{"packing_key", key_},
                           {"t0", exact(ds.t0)},
                           {"lost0", std::to_string(ds.lost0)},
                           {"surface_height", exact(ds.surface_height)},
                           {"next_network", exact(ds.next_network)},
                           {"samples", std::to_string(partial.samples.size())},
                           {"networks", std::to_string(partial.networks.size())},
                           {"initial_particles", std::to_string(partial.initial_particles)}}});
    series_.flush();
    if (!series_)
      throw OutputError("cannot write '" + (out_ / "series.csv").string() + "' (disk full or a file-size limit?)");
    last_ckpt_ = Clock::now();
    if (o_.interrupt_after_checkpoints > 0 && ++checkpoints_ >= o_.interrupt_after_checkpoints)
      throw SimulationError("interrupted after " + std::to_string(checkpoints_) + " drainage checkpoints (as asked)",
                            w.step);
  }

  void progress(const World& w) {
    tick_.maybe(w, [&](double rate) {
      const double t = w.time - t_open_;
      const double sim_rate = rate / std::max<std::size_t>(1, w.particles.size()) * w.dt;
      char T[64] = "";
      if (!std::isnan(tc_seen_)) std::snprintf(T, sizeof T, " (T = t/T_c = %.2f)", t / tc_seen_);
      report::printf(
          "  [drain] t = %.4f s%s | %zu grains, %zu lost | %.1f M particle-steps/s | ETA <= %s | %s elapsed\n", t, T,
          w.particles.size(), lost_now_, rate / 1e6,
          duration_text((spec_.max_drain_time - t) / std::max(sim_rate, 1e-12)).c_str(),
          duration_text(elapsed_()).c_str());
    });
  }

  const SinkholeCase& c_;
  const CaseRunOptions& o_;
  const SinkholeSpec& spec_;
  const fs::path out_;
  const Say say_;
  const std::function<double()> elapsed_;
  std::string key_;
  std::ofstream series_;
  Ticker tick_;
  double tc_seen_ = NAN, t_open_ = 0.0;
  std::size_t lost_now_ = 0, next_frame_ = 0;
  Clock::time_point last_ckpt_ = Clock::now();
  int checkpoints_ = 0;
};

}  // namespace

int run_sinkhole_case(const SinkholeCase& c, const CaseRunOptions& o) {
  if (c.is_ensemble()) return run_sinkhole_ensemble(c, o);
  const fs::path out = o.out_dir.empty() ? fs::path(c.directory) : fs::path(o.out_dir);
  fs::create_directories(out);
  const Say say{o.quiet};
  const auto t_start = Clock::now();
  auto elapsed = [t_start] { return std::chrono::duration<double>(Clock::now() - t_start).count(); };
  SinkholeSpec spec = c.spec;
  if (o.threads > 0) spec.threads = o.threads;
  replace_file(out / "config.toml", c.text);
  say("demcal run: sinkhole case '%s' (%s)\n  box %.0f x %.1f mm, D_t = %.0f mm, B = %.0f mm, S = %g (grains %.2f-%.2f "
      "mm), %s\n",
      c.name.c_str(), c.source.c_str(), spec.width * 1e3, spec.thickness() * 1e3, spec.soil_height * 1e3,
      spec.gate_width * 1e3, spec.scale, spec.dmin() * 1e3, spec.dmax() * 1e3,
      spec.periodic_y ? "periodic across the thickness" : "front and back faces");

  // --- packing fit, then the box ---
  const FitOutcome fit = fit_case_packing(c, o, spec, out, say);
  const std::string fit_summary = fit.summary;
  CaseBox box = case_box(c, o, spec, out, say, elapsed);
  const std::string key = packing_key(spec);
  const World& packing = box.packing;
  const double packing_seconds = box.seconds;
  PackingReport pr = measure_packing(spec, packing);
  pr.simulated_time = packing.time;  // the preparation's simulated time (its World starts at 0)
  say("packing: %zu grains, surface at %.1f mm, void ratio %.4f in the core (%.4f over the whole layer)%s, %s\n",
      pr.particles, pr.surface_height * 1e3, pr.core.void_ratio, pr.whole.void_ratio,
      std::isnan(c.target_void_ratio) ? "" : (", target " + std::to_string(c.target_void_ratio).substr(0, 5)).c_str(),
      duration_text(packing_seconds).c_str());

  // written before the drainage too: an ensemble's later realisations start from its fit as soon as
  // the first realisation's packing is done (engine/campaign_plan.hpp), not after its drainage
  write_packing_summary(out, c, spec, pr, fit_summary, packing_seconds);
  if (o.packing_only) {
    say("wrote %s (--packing-only: no drainage)\n", (out / "packing_summary.toml").string().c_str());
    return 0;
  }

  // --- drainage (checkpointed; --resume continues a drainage that was interrupted) ---
  double drain_seconds = 0;
  const SinkholeResult res = CaseDrainage(c, o, spec, out, say, elapsed).run(packing, key, drain_seconds);
  const double Tc = res.critical_time;
  const double rate = res.particle_steps / std::max(res.stepping_seconds, 1e-9);
  say("drain: %.4f s simulated in %s, %.2f M particle-steps/s; %zu grains lost of %zu\n", res.samples.back().t,
      duration_text(drain_seconds).c_str(), rate / 1e6, res.samples.back().lost, res.initial_particles);
  say("stages (s after the gate opened): 2 (zone above B/2) %.4f | 3 (surface settles = T_c) %.4f | 4 (open channel) "
      "%.4f\n",
      res.stages.stage2, res.stages.stage3, res.stages.stage4);

  write_case_fields(out, spec, res, Tc);
  write_case_pictures(out, c, spec, res, Tc);

  write_case_summary(out, c, spec, pr, fit_summary, res, packing_seconds, box.reused, drain_seconds, rate, elapsed());
  say("wrote %s: series.csv, fields.h5, networks.h5, snapshots.h5/.xdmf, summary.toml and PNGs; %s in all\n",
      out.string().c_str(), duration_text(elapsed()).c_str());
  return 0;
}

}  // namespace demcal::engine
