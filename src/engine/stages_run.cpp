// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal calibrate` and `demcal sweep`: angle-of-repose studies on the lifting-cylinder test
// (config schema in engine/study_config.hpp).
//
// calibrate: the stages in order; each fits its parameters with NLopt to its target AoR, every
// candidate evaluated with K packings (mean of the chosen estimator). Outputs in the directory:
//   <stage>.log.h5          every evaluation the moment it finishes (resumable: --resume)
//   <stage>_objective.png   misfit per evaluation and best so far
//   <stage>_aor.png         AoR (mean +- standard error) per evaluation, with the target band
//   <stage>_pile_side.png   side view of the pile of the evaluation with the smallest misfit (its
//                           first seed; the caption says so: not the answer) with its flank lines
//   <stage>_final_pile.h5/.xdmf  that pile for ParaView
//   result.toml             fitted values with uncertainty, per stage
//   evaluations.csv         all evaluations, one row per seed
// sweep: every point of the grid, the same evaluation; sweep.log.h5, sweep.csv, sweep.png.
#include "engine/report.hpp"
#include "engine/sinkhole_case.hpp"
#include "io/toml_reader.hpp"
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "engine/batch_study.hpp"
#include "engine/runner.hpp"
#include "engine/output_dir.hpp"
#include "engine/case_run.hpp"
#include "calib/batch.hpp"
#include "calib/ensemble.hpp"
#include "calib/optimiser.hpp"
#include "calib/root_fit.hpp"
#include "core/error.hpp"
#include "core/stats.hpp"
#include "engine/joint_study.hpp"
#include "engine/aor_values.hpp"
#include "engine/size_bridge_run.hpp"
#include "engine/stage_chain_run.hpp"
#include "engine/evaluator.hpp"
#include "engine/search.hpp"
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"
#include "io/checkpoint.hpp"
#include "io/evaluation_log.hpp"
#include "io/csv_table.hpp"
#include "io/plot.hpp"
#include "io/snapshot.hpp"
#include "engine/study_config.hpp"
#include "measure/angle_of_repose.hpp"
#include "objectives/registry.hpp"
#include "version.hpp"
#include "core/replaced_file.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;
using experiments::LiftingCylinderSpec;

namespace {

// How the stages evaluate a candidate: through the engine (engine/joint_study.hpp), as the
// single-test study of the candidate's inputs (its seeds side by side, each on its own rank under
// mpirun). Keeps the first seed's pile (the pictures of the best candidate; under mpirun it ran
// here, on rank 0), prints each seed's stage every 20 s and counts the packings re-used.
class Candidates {
 public:
  Candidates(const engine::StudyConfig& c, const std::string& out, bool quiet) : c_(c), out_(out), quiet_(quiet) {
    fs::create_directories(out + "/piles");
  }

  // One candidate: K seeds (`seeds`, non-empty: instead of the [evaluation] seeds). Throws
  // SimulationError (caught by the optimiser) if a seed failed.
  calib::Evaluation evaluate(const LiftingCylinderSpec& spec, const std::string& pile_stem, double target,
                             const std::vector<std::uint64_t>& seeds = {}) {
    const engine::JointStudy study = engine::single_test_study(c_, spec, target);
    const engine::Engine engine(study, out_ + "/packings");
    const auto t0 = std::chrono::steady_clock::now();
    auto last = t0;
    std::map<std::uint64_t, std::string> status;
    engine::CandidateOptions o;
    o.seeds = seeds;
    o.runs = [&](const std::string&, const std::vector<engine::SeedRun>& runs) {
      for (const auto& r : runs) reused_ += r.packing_reused;
      if (engine::gather_failures(runs).empty() && runs.front().ran_here)
        io::write_checkpoint(pile_stem + ".h5", runs.front().measurements.final_state);
    };
    return engine.evaluate(
        {}, {},
        [&](const engine::RunStatus& st) {
          if (quiet_) return;
          status[st.seed] = st.stage + " t=" + fmt2(st.time) + " s";
          const auto now = std::chrono::steady_clock::now();
          if (std::chrono::duration<double>(now - last).count() < 20) return;
          last = now;
          std::string line = "    ...";
          for (const auto& [seed, s] : status) line += " seed " + std::to_string(seed) + ": " + s + ";";
          report::printf("%s %s elapsed\n", line.c_str(), hms(std::chrono::duration<double>(now - t0).count()).c_str());
        },
        o);
  }

  int packings_reused() const { return reused_; }
  int concurrent_runs() const { return engine::SeedEvaluator(engine::single_test_evaluation(c_)).concurrent_runs(); }

 private:
  static std::string fmt2(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
  }
  const engine::StudyConfig& c_;
  std::string out_;
  bool quiet_;
  int reused_ = 0;
};

// Side view + ParaView file of a saved pile.
void pile_outputs(const std::string& pile_checkpoint, const std::string& stem, const std::string& what) {
  const World w = io::read_checkpoint(pile_checkpoint);
  measure::AngleOfReposeOptions o;
  const measure::PileParticles pile{w.particles.x, w.particles.radius};
  const measure::AngleOfRepose a = measure::angle_of_repose(pile, o);
  std::vector<measure::FlankLine> flanks;
  for (const auto& f : a.silhouette_flanks)
    if (f.view_angle == 0.0) flanks.push_back(f);
  char cap[256];
  std::snprintf(cap, sizeof cap, "%s: silhouette %.1f +- %.1f deg, profile %.1f +- %.1f deg, cone %.1f deg",
                what.c_str(), a.silhouette.mean_deg, a.silhouette.spread_deg, a.profile.mean_deg, a.profile.spread_deg,
                a.cone.mean_deg);
  io::write_pile_side_png(stem + "_pile_side.png", pile, o.axis_point, 0.0, flanks, cap);
  io::SnapshotWriter snap(stem + "_final_pile");
  snap.write(w);
}

void append_csv(const std::string& path, const std::vector<std::string>& names, const std::string& stage, int index,
                const calib::Evaluation& e) {
  const bool fresh = !fs::exists(path);
  std::ofstream f(path, std::ios::app);
  if (fresh) {
    f << "stage,evaluation";
    for (const auto& n : names) f << "," << n;
    f << ",seed,aor_deg";
    for (const char* est : kAorEstimators) f << ",aor_" << est << "_deg";
    f << ",objective,failed,wall_seconds\n";
  }
  for (std::size_t k = 0; k < std::max<std::size_t>(1, e.seeds.size()); ++k) {
    f << stage << "," << index;
    for (double x : e.x) f << "," << x;
    f << "," << (k < e.seeds.size() ? std::to_string(e.seeds[k]) : "") << ","
      << (k < e.values.size() ? e.values[k] : NAN);
    for (const char* est : kAorEstimators) {
      const std::vector<double>* v = aor_seed_values(e, std::string("aor_") + est + "_deg");
      f << "," << (v && k < v->size() ? (*v)[k] : NAN);
    }
    f << "," << e.objective << "," << e.failed << "," << e.wall_seconds << "\n";
  }
  f.close();
  if (!f)
    throw OutputError("cannot append to '" + path + "' (disk full or a file-size limit?); the evaluation log keeps it");
}

struct StageContext {
  const engine::StudyConfig& c;
  const engine::StudyStage& stage;
  const std::string& out;
  bool resume;
  double tolerance;
};

// Every seed's angle by one estimator, per successful evaluation (the logged measurements; a log
// written before they were kept gives only the stage's own estimator, from its values).
std::vector<calib::SeedPoints> seed_points(const std::vector<calib::Evaluation>& evs, const std::string& estimator,
                                           const std::string& chosen) {
  std::vector<calib::SeedPoints> out;
  for (const auto& e : evs) {
    if (e.failed || e.x.size() != 1) continue;
    if (const std::vector<double>* v = aor_seed_values(e, "aor_" + estimator + "_deg"))
      out.push_back({e.x[0], *v});
    else if (estimator == chosen)
      out.push_back({e.x[0], e.values});
  }
  return out;
}

// Seed runs of the successful evaluations (the cost of the answer).
std::size_t seed_runs(const std::vector<calib::Evaluation>& all) {
  std::size_t n = 0;
  for (const auto& e : all)
    if (!e.failed) n += e.seeds.size();
  return n;
}

// The seeds already run at parameter value x (every successful evaluation there).
std::vector<std::uint64_t> seeds_at(const std::vector<calib::Evaluation>& all, double x) {
  std::vector<std::uint64_t> s;
  for (const auto& e : all)
    if (!e.failed && e.x.size() == 1 && e.x[0] == x) s.insert(s.end(), e.seeds.begin(), e.seeds.end());
  return s;
}

// The next final evaluation: where and with which seeds. Adaptive seeds (issue 15): the evaluated
// value nearest the fitted root gets the seeds it lacks up to final_seeds (the same packings as
// every other candidate: common random numbers); once it has them, more seeds there while its
// standard error is above a third of the tolerance and it lies within xtol of the root; else a new
// value at the root with the [evaluation] seeds, when the budget leaves room to bring it to
// final_seeds afterwards.
struct FinalStep {
  double x = 0.0;
  std::vector<std::uint64_t> seeds;
};
FinalStep next_final_step(const StageContext& ctx, const std::vector<calib::Evaluation>& all, double root,
                          int steps_left) {
  double c = root, best = INFINITY;
  for (const auto& e : all)
    if (!e.failed && e.x.size() == 1 && std::fabs(e.x[0] - root) < best) best = std::fabs(e.x[0] - root), c = e.x[0];
  if (!std::isfinite(best)) return {root, ctx.c.seeds};
  const std::vector<std::uint64_t> have = seeds_at(all, c);
  const std::size_t want = std::max<std::size_t>(ctx.c.final_seeds, ctx.c.seeds.size());
  if (have.size() < want) return {c, engine::more_seeds(ctx.c, have, want - have.size())};
  std::vector<double> y;
  for (const auto& e : all)
    if (!e.failed && e.x.size() == 1 && e.x[0] == c) y.insert(y.end(), e.values.begin(), e.values.end());
  const bool near = std::fabs(c - root) <= ctx.c.optimiser.xtol_abs;
  if ((near && sample_stats(y).standard_error > ctx.c.tolerance_deg / 3) || steps_left < 2)
    return {c, engine::more_seeds(ctx.c, have, ctx.c.seeds.size())};
  return {root, ctx.c.seeds};
}

// After the search: final evaluations near the fitted root (next_final_step), refitted after each,
// until the root's interval is within xtol or the evaluations left in the budget (at least one)
// are spent. They are logged in <stage>_final.log.h5 (a resumed run reads them back in order).
// Appends the successful ones to `all`; returns the number of final evaluations and sets `why` to
// the reason they stopped.
int final_points(const StageContext& ctx, Candidates& study, const LiftingCylinderSpec& spec, const calib::Parameter& p,
                 const calib::CalibrationResult& r, std::vector<calib::Evaluation>& all, std::string& why) {
  if (ctx.c.final_seeds <= 0) return 0;
  const std::string path = ctx.out + "/" + ctx.stage.name + "_final.log.h5";
  io::Hdf5EvaluationLog log(path, {p.name}, ctx.c.text, ctx.resume && fs::exists(path));
  const int budget = std::max(1, ctx.c.optimiser.max_evaluations - r.evaluations);
  const std::string est = ctx.c.estimator;
  for (int k = 0;; ++k) {
    // the stop rule reads the simulations' part of the interval (no lab realisation: more seeds
    // cannot shrink that part, calib/root_fit.hpp)
    const calib::RootFit f = calib::fit_root(seed_points(all, est, est), ctx.stage.target_aor,
                                             ctx.c.target_standard_error, ctx.c.confidence, p.lo, p.hi);
    if (k > 0 && f.bounded && 0.5 * (f.hi - f.lo) <= ctx.c.optimiser.xtol_abs) {
      why = "the interval is within xtol";
      return k;
    }
    if (k >= budget) {
      why = "the evaluation budget is spent";
      return k;
    }
    const FinalStep step = next_final_step(ctx, all, f.ok ? std::clamp(f.root, p.lo, p.hi) : r.best_x[0], budget - k);
    calib::Evaluation e;
    const bool replayed = static_cast<std::size_t>(k) < log.evaluations().size();
    if (replayed) {
      e = log.evaluations()[k];
    } else {
      LiftingCylinderSpec s = spec;
      experiments::lifting_cylinder_fields().assign_candidate(s, p.name, step.x);  // within [lo, hi]
      const auto t0 = std::chrono::steady_clock::now();
      try {
        e = study.evaluate(s, ctx.out + "/piles/" + ctx.stage.name + "_final" + std::to_string(k + 1),
                           ctx.stage.target_aor, step.seeds);
      } catch (const SimulationError& err) {
        e = {};
        e.failed = true, e.message = err.what(), e.seeds = step.seeds;
      }
      e.x = {step.x};
      e.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      log.append(e);
    }
    append_csv(ctx.out + "/evaluations.csv", {p.name}, ctx.stage.name + "_final", k + 1, e);
    if (!e.failed) all.push_back(e);
    std::vector<double> y;  // every seed at this value so far
    for (const auto& q : all)
      if (!q.failed && q.x.size() == 1 && q.x[0] == e.x[0]) y.insert(y.end(), q.values.begin(), q.values.end());
    const SampleStats m = sample_stats(y);
    if (e.failed)
      report::printf("  final %d%s: %s = %.4f FAILED: %s\n", k + 1, replayed ? " (from log)" : "", p.name.c_str(),
                     e.x[0], e.message.c_str());
    else
      report::printf("  final %d%s: %s = %.4f  +%zu seed(s)  AoR %.2f +- %.2f deg over %zu seeds there\n", k + 1,
                     replayed ? " (from log)" : "", p.name.c_str(), e.x[0], e.values.size(), m.mean, m.standard_error,
                     y.size());
  }
}

void print_fit(const char* what, const std::string& name, const calib::RootFit& f, double confidence) {
  if (!f.ok) {
    report::printf("  %s: no fit (%s)\n", what, f.note.c_str());
    return;
  }
  report::printf(
      "  %s: %s = %.4f, %.0f %% interval [%.4f, %.4f]%s%s (slope %.1f deg per unit, %d seed points at %d values)\n",
      what, name.c_str(), f.root, 100 * confidence, f.lo, f.hi, f.bounded ? "" : " NOT IDENTIFIED",
      f.note.empty() ? "" : (" - " + f.note).c_str(), f.slope, f.points, f.values);
}

void write_fit_picture(const std::string& path, const std::string& name, const std::vector<calib::SeedPoints>& pts,
                       const calib::RootFit& f, double target, double tol, const std::string& estimator,
                       double confidence) {
  io::LinePlot p;
  p.title = "angle of repose (" + estimator + ") against " + name;
  p.xlabel = name;
  p.ylabel = "AoR (deg)";
  io::PlotSeries seeds{"each seed", {}, {}, {}, false, true}, means{"mean +- s.e.", {}, {}, {}, false, true};
  std::map<double, std::vector<double>> at;  // every seed at each value (a final point adds seeds to one)
  for (const auto& q : pts) {
    for (double y : q.y)
      if (std::isfinite(y)) seeds.x.push_back(q.x), seeds.y.push_back(y);
    at[q.x].insert(at[q.x].end(), q.y.begin(), q.y.end());
  }
  for (const auto& [x, ys] : at) {
    const SampleStats m = sample_stats(ys);
    means.x.push_back(x), means.y.push_back(m.mean), means.yerr.push_back(m.standard_error);
  }
  p.series = {seeds, means};
  if (f.ok) {
    char label[160];
    std::snprintf(label, sizeof label, "fit: root %.4f, %.0f %% interval [%.4f, %.4f]", f.root, 100 * confidence, f.lo,
                  f.hi);
    io::PlotSeries line{label, {}, {}, {}, true, false};
    line.colour = 2;
    for (double x : {f.x_lo, f.x_hi}) line.x.push_back(x), line.y.push_back(f.intercept + f.slope * x);
    p.series.push_back(line);
    if (std::isfinite(f.t_quantile)) {  // the line's confidence band (the same level as the interval)
      char band[64];
      std::snprintf(band, sizeof band, "%.0f %% confidence band of the line", 100 * confidence);
      io::PlotSeries lo{band, {}, {}, {}, true, false}, hi{"", {}, {}, {}, true, false};
      lo.colour = hi.colour = 2, lo.dashed = hi.dashed = true;
      for (int k = 0; k <= 24; ++k) {
        const double x = f.x_lo + (f.x_hi - f.x_lo) * k / 24.0, y = f.intercept + f.slope * x;
        lo.x.push_back(x), lo.y.push_back(y - f.band(x));
        hi.x.push_back(x), hi.y.push_back(y + f.band(x));
      }
      p.series.push_back(lo), p.series.push_back(hi);
    }
  }
  p.hlines = {{target, "target +- tolerance", tol}};
  io::write_png(path, p);
}

// The target's own standard error s_m at the answer (calib/root_fit.hpp) and its degrees of
// freedom (0: taken as known): given by the study, as given; a photograph's, the spread of its
// 2-flank view about its pile's silhouette mean from every simulated pile's flank spread
// (calib::photo_view_error), unless the photograph's own two flanks differ by more than the
// simulated piles' flanks do (an F test at the 99 % level: then this pile, or this photograph, is
// not like the simulated ones, and its own |left - right| / 2 is used, with its one degree of
// freedom), or no pile logged its flank spread (a log of an older demcal: the photograph's own).
// `why` says which.
double target_error_at_answer(const engine::StudyConfig& c, const std::vector<calib::Evaluation>& evs, std::string& why,
                              double& dof) {
  why.clear();
  dof = 0.0;
  if (c.target_photo.empty() || c.target_standard_error_given) return c.target_standard_error;
  std::vector<double> spreads;
  for (const auto& e : evs) {
    if (e.failed) continue;
    if (const std::vector<double>* v = aor_seed_values(e, "aor_silhouette_spread_deg"))
      spreads.insert(spreads.end(), v->begin(), v->end());
  }
  const int views = measure::AngleOfReposeOptions{}.views;
  const double own = c.target_standard_error;
  const calib::PhotoError p = calib::photo_error(spreads, views, own);
  dof = p.dof;
  if (p.piles == 0)
    why = "the photograph's own left / right spread";
  else if (!p.pooled)
    why = "the photograph's own left / right spread, with its one degree of freedom: its flanks differ by " +
          io::num(2 * own) + " deg, more than the simulated piles' flanks do (flank sd " + io::num(p.flank_sd) +
          " deg over " + std::to_string(p.piles) + " piles; F = " + io::num(p.F) + " above its 99 % point " +
          io::num(p.F99) + ")";
  else
    why = "a photograph's 2 flanks about the mean of its pile's " + std::to_string(2 * views) + " flanks: flank sd " +
          io::num(p.flank_sd) + " deg pooled over " + std::to_string(p.piles) + " simulated piles (" + io::num(p.dof) +
          " degrees of freedom), times sqrt(1/2 - 1/" + std::to_string(2 * views) +
          "); the photograph's own left / right spread, " + io::num(own) + " deg (F = " + io::num(p.F) +
          ", below its 99 % point " + io::num(p.F99) + "), is one degree of freedom";
  return p.sd;
}

// What the interval counts (issue 26): the target's standard error and where it comes from, the
// simulations' part of the interval, and how the interval would shrink with more lab piles or
// more simulated seeds (calib/root_fit.hpp, RootFit::planned_half_width).
void write_target_noise(const engine::StudyConfig& c, const calib::Parameter& p, const calib::RootFit& f, double s_m,
                        const std::string& s_m_why, std::ostringstream& result) {
  std::string source;
  if (c.lab_realisations > 0)
    source =
        "the realisation spread of " +
        (c.lab_realisations == 1 ? std::string("one lab pile") : std::to_string(c.lab_realisations) + " lab piles") +
        " at the answer (the seed-level residual sd of the line, " + io::num(f.residual_sd) + " deg)";
  if (s_m > 0)
    source += std::string(source.empty() ? "" : ", and ") +
              (c.target_standard_error_given ? std::string("target_standard_error given by the study")
                                             : "the photograph's own measurement error (" + s_m_why + ")") +
              " (" + io::num(s_m) + " deg)";
  if (source.empty()) source = "none: the target is treated as exact (lab_realisations = 0)";
  result << "target_standard_error = " << f.target_sd << "\ntarget_standard_error_source = \"" << source
         << "\"\nlab_realisations = " << c.lab_realisations << "\n"
         << p.name << "_simulation_ci95 = [" << f.sim_lo << ", " << f.sim_hi << "]\n";
  report::printf("  the interval counts: %s; the simulations alone give [%.4f, %.4f]\n", source.c_str(), f.sim_lo,
                 f.sim_hi);
  if (!f.ok) return;
  result << "plan_lab_realisations = [1, 2, 4, 8]\nplan_half_width_by_lab_realisations = [";
  for (int n : {1, 2, 4, 8}) result << (n > 1 ? ", " : "") << f.planned_half_width(1.0, n);
  result << "]\nplan_seed_factor = [1, 2, 4]\nplan_half_width_by_seed_factor = [";
  for (int m : {1, 2, 4}) result << (m > 1 ? ", " : "") << f.planned_half_width(m, c.lab_realisations);
  result << "]\n";
  report::printf(
      "  95 %% half-width with 1 / 2 / 4 / 8 lab piles: %.3f / %.3f / %.3f / %.3f; with 2x / 4x the seeds: %.3f / "
      "%.3f\n",
      f.planned_half_width(1, 1), f.planned_half_width(1, 2), f.planned_half_width(1, 4), f.planned_half_width(1, 8),
      f.planned_half_width(2, c.lab_realisations), f.planned_half_width(4, c.lab_realisations));
}

// A one-parameter stage's answer: the final point at the root, then the root and its interval by
// inverse prediction for every estimator (calib/root_fit). Returns the stage's value.
// Sets `answer` (value, own interval, the final point, every successful evaluation); where earlier
// stages will be carried into it (`carried`), its own interval's key is <p>_own_ci95.
calib::RootFit one_parameter_answer(const StageContext& ctx, Candidates& study, const LiftingCylinderSpec& spec,
                                    const calib::Parameter& p, const std::vector<calib::Evaluation>& evs,
                                    const calib::CalibrationResult& r, std::ostringstream& result, bool carried,
                                    StageAnswer& answer) {
  const std::string chosen = ctx.c.estimator;
  std::vector<calib::Evaluation> all = evs;
  std::string why;
  const int finals = final_points(ctx, study, spec, p, r, all, why);
  std::string s_m_why;
  double s_m_dof = 0;
  const double s_m = target_error_at_answer(ctx.c, all, s_m_why, s_m_dof);
  const calib::RootFit primary = calib::fit_root(seed_points(all, chosen, chosen), ctx.stage.target_aor, s_m,
                                                 ctx.c.confidence, p.lo, p.hi, ctx.c.lab_realisations, s_m_dof);
  print_fit(("fitted (" + chosen + ", the study's estimator)").c_str(), p.name, primary, ctx.c.confidence);
  const double value = primary.ok ? std::clamp(primary.root, p.lo, p.hi) : r.best_x[0];
  const double half = 0.5 * (primary.sim_hi - primary.sim_lo), xtol = ctx.c.optimiser.xtol_abs;
  const bool within = primary.sim_bounded && half <= xtol;
  // the evaluated value nearest the answer and its seeds (the "final point")
  double nearest_x = value, gap = INFINITY;
  for (const auto& e : all)
    if (!e.failed && e.x.size() == 1 && std::fabs(e.x[0] - value) < gap)
      gap = std::fabs(e.x[0] - value), nearest_x = e.x[0];
  const std::size_t final_n = seeds_at(all, nearest_x).size();
  report::printf(
      "  %d final evaluation(s); %zu seeds at %s = %.4f, the value nearest the answer; stopped because %s: the "
      "simulations' part of the interval has half-width %s %s xtol %s%s\n",
      finals, final_n, p.name.c_str(), nearest_x, why.empty() ? "none were asked" : why.c_str(), io::num(half).c_str(),
      within ? "<=" : ">", io::num(xtol).c_str(), within ? "" : " (raise max_evaluations, seeds or final_seeds)");
  const bool identified = primary.identified_in(p.lo, p.hi);
  result << p.name << " = " << value << "\n"
         << p.name << (carried ? "_own_ci95 = [" : "_ci95 = [") << primary.lo << ", " << primary.hi << "]\n"
         << "identified = " << (identified ? "true" : "false") << "\n"
         << "interval_within_xtol = " << (within ? "true" : "false") << "\n"
         << "confidence = " << ctx.c.confidence << "\nestimator = \"" << chosen << "\"\nseeds = " << ctx.c.seeds.size()
         << "\nfinal_seeds = " << final_n << "\nfinal_point = " << nearest_x << "\nfinal_evaluations = " << finals
         << "\nseed_runs = " << seed_runs(all) << "\nslope_deg_per_unit = " << primary.slope
         << "\nmethod = \"OLS line through every seed of the evaluations nearest the root; Fieller interval\"\n"
         << "wall_protocol = \"" << experiments::wall_protocol(spec) << "\"\n";
  if (!primary.note.empty()) result << "note = \"" << primary.note << "\"\n";
  if (primary.ok && (primary.root < p.lo || primary.root > p.hi)) {
    result << "answer = \"not reached: the target lies beyond what " << p.name << " in [" << p.lo << ", " << p.hi
           << "] gives (the line's root is " << primary.root << ")\"\n";
    report::printf(
        "  answer: not reached: the target lies beyond what %s in [%g, %g] gives (the line's root is %.4g)\n",
        p.name.c_str(), p.lo, p.hi, primary.root);
  } else if (!identified) {
    result << "answer = \"not identified by this measurement: " << p.name << " anywhere in [" << primary.lo << ", "
           << primary.hi << "]\"\n";
    report::printf("  answer: not identified by this measurement: %s anywhere in [%.4f, %.4f]\n", p.name.c_str(),
                   primary.lo, primary.hi);
  }
  write_target_noise(ctx.c, p, primary, s_m, s_m_why, result);
  for (const char* est : kAorEstimators) {
    if (est == chosen) continue;
    const calib::RootFit f = calib::fit_root(seed_points(all, est, chosen), ctx.stage.target_aor, s_m, ctx.c.confidence,
                                             p.lo, p.hi, ctx.c.lab_realisations, s_m_dof);
    print_fit((std::string("the ") + est + " estimator would give").c_str(), p.name, f, ctx.c.confidence);
    answer.fits[est] = f;
    if (f.ok)
      result << p.name << "_" << est << " = " << f.root << "\n"
             << p.name << "_" << est << "_ci95 = [" << f.lo << ", " << f.hi << "]\n"
             << p.name << "_" << est << "_simulation_ci95 = [" << f.sim_lo << ", " << f.sim_hi << "]\n";
  }
  write_fit_picture(ctx.out + "/" + ctx.stage.name + "_aor.png", p.name, seed_points(all, chosen, chosen), primary,
                    ctx.stage.target_aor, ctx.tolerance, chosen, ctx.c.confidence);
  answer.stage = ctx.stage.name, answer.parameter = p.name, answer.target = ctx.stage.target_aor;
  answer.value = value, answer.lo = primary.lo, answer.hi = primary.hi, answer.identified = identified;
  answer.fit = primary, answer.set = ctx.stage.set, answer.x_ref = nearest_x;
  answer.fits[chosen] = primary;
  for (const auto& e : all)
    if (!e.failed) answer.evaluations.push_back(e);
  return primary;
}

// The header lines of a calibration.
void print_calibration_header(const engine::StudyConfig& c, const std::string& out, const Candidates& study) {
  report::printf("demcal %s calibrate %s -> %s\n", DEMCAL_VERSION, c.source.c_str(), out.c_str());
  report::printf(
      "  test: lifting cylinder D = %.0f mm, H = %.0f mm, S = %g, lift %.0f mm/s; estimator %s; %zu seeds, "
      "%d at a time x %d thread(s)\n",
      c.test.diameter * 1e3, c.test.fill_height * 1e3, c.test.scale, c.test.lift_speed * 1e3, c.estimator.c_str(),
      c.seeds.size(), study.concurrent_runs(), c.threads_per_run);
  report::printf("  walls: %s\n", experiments::wall_protocol(c.test).c_str());
  if (!c.target_note.empty()) report::printf("  %s\n", c.target_note.c_str());
}

// The tolerance a stage stops at (raised to the measured noise) and its successful evaluations.
struct StageNoise {
  double tol = 0.0;
  bool noted = false;
  std::vector<calib::Evaluation> seen;
};

// The optimiser settings of a stage: for one parameter the secant's residual, and the stop rule
// (the root's interval within xtol); the tolerance is raised to the measured noise, once said.
calib::OptimiserSettings stage_settings(const engine::StudyConfig& c, const engine::StudyStage& stage,
                                        const std::vector<calib::Parameter>& params, StageNoise& noise) {
  calib::OptimiserSettings os = c.optimiser;
  const bool one = params.size() == 1;
  if (one)  // for "secant": the signed distance of the seed mean from the target
    os.residual = [&stage](const calib::Evaluation& e) { return sample_stats(e.values).mean - stage.target_aor; };
  os.stop_when = [&c, &stage, &params, &noise, one](const calib::Evaluation& e) -> std::string {
    const SampleStats m = sample_stats(e.values);
    if (m.standard_error > noise.tol) {
      if (!noise.noted)
        report::printf(
            "  note: tolerance %.2f deg is below the measured noise (standard error %.2f deg over %zu "
            "seeds); using %.2f deg\n",
            noise.tol, m.standard_error, e.values.size(), m.standard_error);
      noise.noted = true;
      noise.tol = m.standard_error;
    }
    // one parameter: stop once the root's interval (calib/root_fit over every evaluation so far) is
    // within xtol; an angle within the tolerance of the target is not yet a known root. The
    // simulations' part of it: the lab realisation's part does not shrink with more evaluations.
    if (!one) return "";
    noise.seen.push_back(e);
    const calib::RootFit f = calib::fit_root(seed_points(noise.seen, c.estimator, c.estimator), stage.target_aor,
                                             c.target_standard_error, c.confidence, params[0].lo, params[0].hi);
    if (!(f.bounded && 0.5 * (f.hi - f.lo) <= c.optimiser.xtol_abs)) return "";
    char b[200];
    std::snprintf(b, sizeof b, "the %.0f %% interval of the root, [%.4f, %.4f], is within xtol %g", 100 * c.confidence,
                  f.lo, f.hi, c.optimiser.xtol_abs);
    return b;
  };
  return os;
}

// The progress line of each evaluation (and its evaluations.csv rows), with the stage's ETA.
struct StageProgressPrinter {
  const std::string& out;
  const engine::StudyStage& stage;
  const std::vector<std::string>& names;
  int index = 0;  // of the last evaluation (for the pile file names)
  std::chrono::steady_clock::time_point t_stage = std::chrono::steady_clock::now();
  double new_seconds = 0;
  int new_count = 0;
  void operator()(const calib::Progress& p) {
    index = p.index;
    append_csv(out + "/evaluations.csv", names, stage.name, p.index, *p.evaluation);
    if (!p.replayed) new_seconds += p.evaluation->wall_seconds, ++new_count;
    const SampleStats m = sample_stats(p.evaluation->values);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_stage).count();
    const double eta = new_count ? (p.max_evaluations - p.index) * new_seconds / new_count : NAN;
    report::printf("  [%d/%d]%s %s  ", p.index, p.max_evaluations, p.replayed ? " (from log)" : "",
                   values_text(names, p.evaluation->x).c_str());
    if (p.evaluation->failed)
      report::printf("FAILED: %s", p.evaluation->message.c_str());
    else
      report::printf("AoR %.2f +- %.2f deg", m.mean, m.standard_error);
    // the evaluation's speed: its runs' particle-steps over its wall time (the seeds side by side)
    if (const double steps = particle_steps(*p.evaluation); !p.replayed && steps > 0 && p.evaluation->wall_seconds > 0)
      report::printf("  %.3g M particle-steps in %s (%.2f M/s)", steps / 1e6, hms(p.evaluation->wall_seconds).c_str(),
                     steps / p.evaluation->wall_seconds / 1e6);
    report::printf("  best %s misfit %.3g  elapsed %s  ETA <= %s\n",
                   p.best_x->empty() ? "-" : values_text(names, *p.best_x).c_str(), p.best_objective,
                   hms(elapsed).c_str(), hms(eta).c_str());
  }
};

// Least squares AoR = a + b . x over every successful evaluation (the valley's plane of several
// parameters). Empty when there are too few.
Eigen::VectorXd valley_plane(const std::vector<const calib::Evaluation*>& ok, std::size_t dims) {
  Eigen::VectorXd coef;
  if (ok.size() < dims + 1) return coef;
  Eigen::MatrixXd A(ok.size(), dims + 1);
  Eigen::VectorXd y(ok.size());
  for (std::size_t i = 0; i < ok.size(); ++i) {
    A(i, 0) = 1;
    for (std::size_t k = 0; k < dims; ++k) A(i, k + 1) = ok[i]->x[k];
    y(i) = sample_stats(ok[i]->values).mean;
  }
  return A.colPivHouseholderQr().solve(y);
}

// Several parameters against one angle: the valley of equally good points (printed and in result).
void report_valley(const Eigen::VectorXd& coef, const std::vector<std::string>& names,
                   const std::vector<const calib::Evaluation*>& ok, double target, double tol,
                   std::ostringstream& result) {
  report::printf("  valley (local linear fit AoR = %.2f", coef(0));
  for (std::size_t k = 0; k < names.size(); ++k) report::printf(" %+.2f %s", coef(k + 1), names[k].c_str());
  report::printf("): every point on AoR = %.2f fits equally well.\n  evaluated points within %.2f deg:\n", target, tol);
  result << "valley_fit = [" << coef(0);
  for (std::size_t k = 0; k < names.size(); ++k) result << ", " << coef(k + 1);
  result << "]  # AoR = c0 + c1 x1 + ... ; the valley is c0 + c . x = target_aor\nvalley_points = [";
  bool first = true;
  for (const auto* e : ok) {
    const SampleStats m = sample_stats(e->values);
    if (std::fabs(m.mean - target) > tol) continue;
    report::printf("    %s  AoR %.2f +- %.2f\n", values_text(names, e->x).c_str(), m.mean, m.standard_error);
    result << (first ? "" : ", ") << "[";
    for (std::size_t k = 0; k < e->x.size(); ++k) result << (k ? ", " : "") << e->x[k];
    result << "]";
    first = false;
  }
  result << "]\n";
  if (names.size() == 2 && std::fabs(coef(2)) > 1e-9)
    report::printf("  along the valley, %s = (%.2f - %.2f - %.2f %s) / %.2f\n", names[1].c_str(), target, coef(0),
                   coef(1), names[0].c_str(), coef(2));
}

// A stage's pictures: the angle per evaluation (several parameters; one is drawn against x by
// one_parameter_answer), the objective, and the best evaluation's pile.
void write_stage_pictures(const std::string& out, const engine::StudyStage& stage,
                          const std::vector<std::string>& names, const std::vector<calib::Evaluation>& evs,
                          const std::vector<double>& best_x, std::size_t best, double tol) {
  io::LinePlot aor_plot, obj_plot;
  aor_plot.title = "stage " + stage.name + ": angle of repose per evaluation";
  aor_plot.xlabel = "evaluation";
  aor_plot.ylabel = "AoR (deg, mean +- s.e. over seeds)";
  io::PlotSeries sa{"simulated", {}, {}, {}, true, true};
  obj_plot.title = "stage " + stage.name + ": objective (mean AoR - target)^2";
  obj_plot.xlabel = "evaluation";
  obj_plot.ylabel = "misfit (deg^2)";
  obj_plot.y_from_zero = true;
  io::PlotSeries so{"evaluation", {}, {}, {}, false, true}, sb{"best so far", {}, {}, {}, true, false};
  double running = INFINITY;
  for (std::size_t k = 0; k < evs.size(); ++k) {
    if (evs[k].failed) continue;
    const SampleStats m = sample_stats(evs[k].values);
    sa.x.push_back(k + 1), sa.y.push_back(m.mean), sa.yerr.push_back(m.standard_error);
    so.x.push_back(k + 1), so.y.push_back(evs[k].objective);
    running = std::min(running, evs[k].objective);
    sb.x.push_back(k + 1), sb.y.push_back(running);
  }
  aor_plot.series = {sa};
  aor_plot.hlines = {{stage.target_aor, "target +- tolerance", tol}};
  obj_plot.series = {so, sb};
  if (names.size() > 1) io::write_png(out + "/" + stage.name + "_aor.png", aor_plot);  // one: against x
  io::write_png(out + "/" + stage.name + "_objective.png", obj_plot);
  const std::string pile = out + "/piles/" + stage.name + "_eval" + std::to_string(best + 1) + ".h5";
  if (fs::exists(pile))
    // which pile this is (issue 30 item 15): the evaluation with the smallest misfit, not the answer
    pile_outputs(pile, out + "/" + stage.name,
                 "evaluation " + std::to_string(best + 1) + ", the smallest misfit of stage " + stage.name + " (" +
                     values_text(names, best_x) + ", its first seed; the answer is in result.toml)");
}

// The stage's header lines.
void print_stage_header(const engine::StudyConfig& c, const engine::StudyStage& stage,
                        const std::vector<std::string>& names) {
  report::printf("\nstage '%s': fit", stage.name.c_str());
  for (const auto& n : names) report::printf(" %s", n.c_str());
  report::printf(" to AoR %.2f deg (%s, at most %d evaluations)\n", stage.target_aor, c.optimiser.algorithm.c_str(),
                 c.optimiser.max_evaluations);
  for (const auto& [k, v] : stage.set) report::printf("  set %s = %g\n", k.c_str(), v);
  if (names.size() > 1)
    report::printf(
        "  note: one angle of repose cannot fix %zu parameters. The optimiser's answer is one point of a\n"
        "  valley of equally good pairs; the whole evaluation budget is spent mapping it (no stop at the\n"
        "  first point within tolerance), and the valley is reported at the end of the stage.\n",
        names.size());
}

// One run of the stage's test with exactly these seeds (a failure comes back as a failed
// evaluation), for the carried runs and the size bridge.
SeedsRun seeds_run(Candidates& study, const std::string& out, const engine::StudyStage& stage) {
  return [&study, &out, &stage](const LiftingCylinderSpec& s, const std::vector<std::uint64_t>& seeds,
                                const std::string& tag) {
    calib::Evaluation e;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      e = study.evaluate(s, out + "/piles/" + tag, stage.target_aor, seeds);
    } catch (const SimulationError& err) {
      e = {};
      e.failed = true, e.message = err.what(), e.seeds = seeds;
    }
    e.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return e;
  };
}

// One stage: the search, its answer (into `result` and `spec`), its pictures. Sets `bridge` after
// the last one-parameter stage when the study has a size bridge. Returns 3 when every evaluation
// failed, else 0.
// A stage's `set` holds for that stage only (a glass-bead stage's rolling_friction = 0 and its floor);
// what the later stages keep is its fitted values (into `kept`). A one-parameter stage after others
// carries their intervals into its own (engine/stage_chain_run.hpp) and joins `answers`.
int run_stage(const engine::StudyConfig& c, const engine::StudyStage& stage, const StudyOptions& opt,
              const std::string& out, Candidates& study, LiftingCylinderSpec& kept, std::ostringstream& result,
              std::function<void()>& bridge, std::vector<StageAnswer>& answers) {
  LiftingCylinderSpec spec = kept;
  for (const auto& [k, v] : stage.set) engine::set_test_field(spec, k, v);
  std::vector<calib::Parameter> params;
  for (const auto& f : stage.fit)
    for (const auto& p : c.parameters)
      if (p.name == f) params.push_back(p);
  std::vector<std::string> names;
  for (const auto& p : params) names.push_back(p.name);
  print_stage_header(c, stage, names);

  io::Hdf5EvaluationLog log(out + "/" + stage.name + ".log.h5", names, c.text, opt.resume);
  StageNoise noise;
  noise.tol = c.tolerance_deg;
  const calib::OptimiserSettings os = stage_settings(c, stage, params, noise);
  StageProgressPrinter printer{out, stage, names};
  const auto objective = [&](const std::vector<double>& x) {
    LiftingCylinderSpec s = spec;
    for (std::size_t k = 0; k < x.size(); ++k)
      experiments::lifting_cylinder_fields().assign_candidate(s, names[k], x[k]);
    return study.evaluate(s, out + "/piles/" + stage.name + "_eval" + std::to_string(printer.index + 1),
                          stage.target_aor);
  };
  const calib::CalibrationResult r =
      engine::search(params, {os}, objective, log, [&](const calib::Progress& p) { printer(p); }).result;
  if (r.evaluations > 0 && r.failed == r.evaluations) {
    report::eprintf("demcal: stage '%s': every one of the %d evaluations failed (the first: %s)\n", stage.name.c_str(),
                    r.evaluations, log.evaluations().front().message.c_str());
    return 3;
  }
  const double tol = noise.tol;

  // the best evaluation
  const auto& evs = log.evaluations();
  std::size_t best = 0;
  for (std::size_t k = 0; k < evs.size(); ++k)
    if (!evs[k].failed && evs[k].x == r.best_x) best = k;
  const SampleStats bm = sample_stats(evs[best].values);
  for (std::size_t k = 0; k < names.size(); ++k) engine::set_test_field(spec, names[k], r.best_x[k]);
  report::printf("  stopped: %s\n  best: %s  AoR %.2f +- %.2f deg (target %.2f)\n", r.stop_reason.c_str(),
                 values_text(names, r.best_x).c_str(), bm.mean, bm.standard_error, stage.target_aor);
  result << "\n[" << stage.name << "]\ntarget_aor = " << stage.target_aor << "\naor = " << bm.mean
         << "\naor_standard_error = " << bm.standard_error << "\nevaluations = " << r.evaluations << "\nstop = \""
         << r.stop_reason << "\"\n";
  std::vector<const calib::Evaluation*> ok;
  for (const auto& e : evs)
    if (!e.failed) ok.push_back(&e);
  if (names.size() == 1) {
    const bool carries = std::any_of(answers.begin(), answers.end(), [&](const StageAnswer& a) {
      return a.parameter != names[0] && !stage.set.count(a.parameter);
    });
    StageAnswer now;
    one_parameter_answer({c, stage, out, opt.resume, tol}, study, spec, params[0], evs, r, result, carries, now);
    const double answer = now.value;
    engine::set_test_field(spec, names[0], answer);
    engine::set_test_field(kept, names[0], answer);  // later stages keep the fitted value
    const SeedsRun run = seeds_run(study, out, stage);
    if (carries) {
      if (!carry_earlier_stages(c, answers, stage, now, spec, out, opt.resume, run, result))
        result << names[0] << "_ci95 = [" << now.lo << ", " << now.hi << "]  # its own: nothing carried\n";
    }
    answers.push_back(now);
    if (c.size_bridge.present && &stage == &c.stages.back()) {
      BridgeRequest q{&c, out, opt.resume, spec, params[0], answer, now.fits, stage.target_aor};
      bridge = [q, run, &result] { size_bridge(q, run, result); };
    }
  } else {
    for (std::size_t k = 0; k < names.size(); ++k) {
      result << names[k] << " = " << r.best_x[k] << "\n";
      engine::set_test_field(kept, names[k], r.best_x[k]);
    }
    const Eigen::VectorXd coef = valley_plane(ok, names.size());
    if (coef.size() == static_cast<long>(names.size() + 1))
      report_valley(coef, names, ok, stage.target_aor, tol, result);
  }
  write_stage_pictures(out, stage, names, evs, r.best_x, best, tol);
  return 0;
}

// The calibration's output directory, claimed: refused without --resume when it holds one already;
// on --resume its evaluations.csv is rewritten from the logs. Under mpirun every rank runs the same
// search (the seeds spread over the ranks); the other ranks write their copies of every output
// under <dir>/.rank<N> (replaced by a fresh start, on --resume given rank 0's logs) and print
// nothing, so that rank 0's outputs are the only ones.
std::string calibration_directory(const std::string& dir, bool resume) {
  const calib::ProcessGroup& g = calib::process_group();
  if (!g.is_root()) {
    const std::string own = dir + "/.rank" + std::to_string(g.rank);
    calib::barrier();  // rank 0 has checked (and, on --resume, not yet rewritten) the directory
    fs::remove_all(own);
    fs::create_directories(own);
    if (resume)
      for (const auto& f : fs::directory_iterator(dir))
        if (f.is_regular_file() && f.path().extension() == ".h5") fs::copy_file(f.path(), own / f.path().filename());
    if (!std::freopen("/dev/null", "w", stdout)) throw OutputError("rank " + std::to_string(g.rank) + ": no /dev/null");
    calib::barrier();
    return own;
  }
  fs::create_directories(dir);
  if (!resume && fs::exists(dir + "/evaluations.csv"))
    throw InputError("output directory '" + dir +
                     "' holds a calibration already: continue it with --resume, or remove it");
  calib::barrier();
  calib::barrier();  // the other ranks have copied the logs
  return dir;
}

// On --resume, evaluations.csv is rewritten from the logs; until the calibration has finished, the
// one it had is kept as evaluations.csv.before-resume and put back if the run stops on an error
// (issue 30 item 18: a resume refused for a changed config or a damaged log deleted it). A run
// killed while resuming leaves the kept copy for the next resume, which keeps it again.
class ResumedCsv {
 public:
  ResumedCsv(const std::string& dir, bool resume) : csv_(dir + "/evaluations.csv"), kept_(csv_ + ".before-resume") {
    if (!resume || !calib::process_group().is_root()) return;
    if (fs::exists(kept_))
      fs::remove(csv_);  // a previous resume was killed: its partial rewrite goes, the kept copy stays
    else if (fs::exists(csv_))
      fs::rename(csv_, kept_);
    armed_ = fs::exists(kept_);
  }
  void finished() {
    if (armed_) fs::remove(kept_);
    armed_ = false;
  }
  ~ResumedCsv() {
    if (!armed_) return;
    std::error_code ec;
    fs::rename(kept_, csv_, ec);  // the last complete table back in place
  }

 private:
  std::string csv_, kept_;
  bool armed_ = false;
};

}  // namespace

int run_calibrate(const StudyOptions& opt) {
  const calib::ProcessGroup& group = calib::process_group();
  if (!opt.config.empty()) {
    const std::string text = io::read_config_file(opt.config);
    if (group.size > 1 && (engine::is_joint_study(text) || engine::is_sinkhole_case(text)))
      throw InputError(opt.config +
                       ": under mpirun, calibrate spreads the seeds of lifting-cylinder studies over the ranks; this "
                       "study (joint or sinkhole) runs in one process: start it without mpirun");
    if (engine::is_joint_study(text)) return run_joint_text(opt, text);
    if (engine::is_sinkhole_case(text)) {  // its [calibrate]: an older form of an engine study
      const engine::SinkholeCase c = engine::load_sinkhole_case(text, opt.config);
      if (!c.calibrate.present)
        throw InputError(c.source + ": no [calibrate] table: nothing to calibrate (use `demcal run` to run the case)");
      return run_joint_study(engine::case_calibration_study(c, 0), opt);
    }
  }
  const engine::StudyConfig c = opt.config.empty()
                                    ? engine::load_study_text(engine::default_study_text(), engine::kDefaultStudySource)
                                    : engine::load_study_file(opt.config);
  if (c.stages.empty()) throw InputError(c.source + ": no [[parameter]] to calibrate (and no [[stage]])");
  const std::string out = calibration_directory(opt.out_dir.empty() ? c.output_dir : opt.out_dir, opt.resume);
  std::optional<DirectoryLock> lock;
  if (group.is_root()) lock.emplace(out);
  ResumedCsv csv(out, opt.resume);
  Candidates study(c, out, opt.quiet || !group.is_root());
  const auto t_start = std::chrono::steady_clock::now();
  print_calibration_header(c, out, study);
  if (group.size > 1)
    report::printf(
        "  mpirun: %d processes run the search in lockstep, seed k of each candidate on rank k %% %d; rank 0 "
        "writes every output\n",
        group.size, group.size);

  LiftingCylinderSpec spec = c.test;
  std::ostringstream result;
  std::function<void()> bridge;  // the size bridge after the last stage (one parameter)
  std::vector<StageAnswer> answers;
  result << "# demcal " << DEMCAL_VERSION << " calibrate " << c.source << "\n";
  if (!c.target_photo.empty()) result << "target_photo = \"" << c.target_photo << "\"\n# " << c.target_note << "\n";
  for (const auto& stage : c.stages)
    if (const int rc = run_stage(c, stage, opt, out, study, spec, result, bridge, answers); rc != 0) return rc;
  // two one-parameter stages of two parameters, the second carrying the first: also fitted jointly
  if (answers.size() == 2 && c.stages.size() == 2 &&
      std::count(answers[1].carried.begin(), answers[1].carried.end(), answers[0].parameter))
    joint_fit(c, answers[0], answers[1], out, result);
  if (c.size_bridge.present) {
    if (bridge)
      bridge();
    else
      report::printf("\nsize bridge: skipped (the last stage does not fit exactly one parameter)\n");
  }
  replace_file(out + "/result.toml", result.str());
  csv.finished();
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  report::printf("\nresult: %s/result.toml (pictures and logs beside it); packings re-used %d times; wall time %s\n",
                 out.c_str(), study.packings_reused(), hms(total).c_str());
  return 0;
}

namespace {

// sweep.csv: per point its coordinates, the chosen estimator's mean, standard error, sd, seed
// count and per-seed values (the columns read back by --redraw), the 95 % interval of the mean
// (Student t), then every measurement of the experiment the same way (<name>_mean,
// _standard_error, _ci95_lo, _ci95_hi, _seed<seed>), failed, and the wall time last.
void write_sweep_table(const std::string& path, const std::vector<std::string>& names,
                       const std::vector<calib::BatchPoint>& points, const std::vector<calib::Evaluation>& done,
                       const std::vector<std::uint64_t>& seeds) {
  std::set<std::string> measured;
  for (const auto& e : done)
    for (const auto& [m, v] : e.measurements) measured.insert(m);
  ReplacedFile csv(path);
  for (const auto& nm : names) csv << nm << ",";
  csv << "aor_mean_deg,aor_standard_error_deg,aor_sd_deg,seeds";
  for (auto seed : seeds) csv << ",aor_seed" << seed;
  csv << ",aor_ci95_lo_deg,aor_ci95_hi_deg";
  for (const auto& m : measured) {
    csv << "," << m << "_mean," << m << "_standard_error," << m << "_ci95_lo," << m << "_ci95_hi";
    for (auto seed : seeds) csv << "," << m << "_seed" << seed;
  }
  csv << ",failed,wall_seconds\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const calib::Evaluation& e = done[i];
    const SampleStats m = sample_stats(e.values);
    const calib::Estimate ci = calib::estimate(e.values);
    for (double x : points[i].x) csv << io::exact(x) << ",";
    csv << io::exact(m.mean) << "," << io::exact(m.standard_error) << "," << io::exact(m.sd) << "," << e.values.size();
    for (std::size_t k = 0; k < seeds.size(); ++k) csv << "," << io::exact(k < e.values.size() ? e.values[k] : NAN);
    csv << "," << io::exact(ci.lo) << "," << io::exact(ci.hi);
    for (const auto& name : measured) {
      const auto it = e.measurements.find(name);
      const std::vector<double> v = it == e.measurements.end() ? std::vector<double>(seeds.size(), NAN) : it->second;
      const calib::Estimate s = calib::estimate(v);
      csv << "," << io::exact(s.mean) << "," << io::exact(s.standard_error) << "," << io::exact(s.lo) << ","
          << io::exact(s.hi);
      for (std::size_t k = 0; k < seeds.size(); ++k) csv << "," << io::exact(k < v.size() ? v[k] : NAN);
    }
    csv << "," << e.failed << "," << io::exact(e.wall_seconds) << "\n";
  }
  csv.commit();
}

// The sweep's points: the list of points in the file's order, or the grid (the last axis varies
// fastest).
std::vector<calib::BatchPoint> sweep_points(const engine::StudyConfig& c) {
  std::vector<calib::BatchPoint> points;
  for (std::size_t i = 0; i < c.sweep_points.size(); ++i) points.push_back({i, c.sweep_points[i]});
  if (!c.sweep_points.empty()) return points;
  std::size_t n = 1;
  for (const auto& a : c.sweep_axes) n *= a.values.size();
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> x(c.sweep_axes.size());
    std::size_t r = i;
    for (std::size_t k = c.sweep_axes.size(); k-- > 0;) {
      x[k] = c.sweep_axes[k].values[r % c.sweep_axes[k].values.size()];
      r /= c.sweep_axes[k].values.size();
    }
    points.push_back({i, x});
  }
  return points;
}

// A point's silhouette angle during the rest (experiments/lifting_cylinder: rest_aor_deg.<k>,
// every kRestSampleInterval after the cylinder was removed), per seed; a seed whose pile came to
// rest sooner holds its last angle after it (a pile at rest keeps its angle). Empty when the
// evaluation has no samples (failed, or logged before they were measured).
std::vector<std::vector<double>> rest_series(const calib::Evaluation& e) {
  std::vector<std::vector<double>> per_seed;  // [seed][k]
  if (e.failed) return per_seed;
  for (std::size_t k = 0;; ++k) {
    const auto it = e.measurements.find("rest_aor_deg." + std::to_string(k));
    if (it == e.measurements.end()) break;
    per_seed.resize(it->second.size());
    for (std::size_t j = 0; j < it->second.size(); ++j) {
      double v = it->second[j];
      if (!std::isfinite(v) && !per_seed[j].empty()) v = per_seed[j].back();
      per_seed[j].push_back(v);
    }
  }
  return per_seed;
}

// sweep_rest.csv and sweep_rest.png: per point, the mean angle during the rest over the seeds and
// the 95 % interval of that mean at each sample time (issue 25: a time series as a band). Writes
// nothing and returns false when no point has the series (a table read back from a run made before
// the rest was sampled).
bool write_rest_band(const std::string& out, const std::vector<std::string>& names,
                     const std::vector<calib::BatchPoint>& points, const std::vector<calib::Evaluation>& done) {
  if (std::none_of(done.begin(), done.end(), [](const calib::Evaluation& e) { return !rest_series(e).empty(); }))
    return false;
  ReplacedFile csv(out + "/sweep_rest.csv");
  for (const auto& nm : names) csv << nm << ",";
  csv << "t_after_removal_s,realisations,aor_mean_deg,aor_standard_error_deg,aor_ci95_lo_deg,aor_ci95_hi_deg\n";
  io::LinePlot p;
  p.title = "silhouette angle as the pile comes to rest (dashed: 95 % interval of the mean)";
  p.xlabel = "t after the cylinder was removed (s)";
  p.ylabel = "AoR (deg): mean and 95 % interval of the mean over the seeds";
  int drawn = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::vector<std::vector<double>> per_seed = rest_series(done[i]);
    if (per_seed.empty()) continue;
    io::PlotSeries mean{values_text(names, points[i].x), {}, {}, {}, true, false}, lo{"", {}, {}, {}, true, false},
        hi{"", {}, {}, {}, true, false};
    mean.colour = lo.colour = hi.colour = drawn++;
    lo.dashed = hi.dashed = true;
    std::size_t samples = 0;
    for (const auto& s : per_seed) samples = std::max(samples, s.size());
    for (std::size_t k = 0; k < samples; ++k) {
      std::vector<double> at;
      for (const auto& s : per_seed) at.push_back(s.empty() ? NAN : s[std::min(k, s.size() - 1)]);
      const calib::Estimate m = calib::estimate(at);
      const double t = static_cast<double>(k) * experiments::kRestSampleInterval;
      for (double x : points[i].x) csv << io::exact(x) << ",";
      csv << io::exact(t) << "," << m.n << "," << io::exact(m.mean) << "," << io::exact(m.standard_error) << ","
          << io::exact(m.lo) << "," << io::exact(m.hi) << "\n";
      mean.x.push_back(t), mean.y.push_back(m.mean);
      lo.x.push_back(t), lo.y.push_back(m.lo), hi.x.push_back(t), hi.y.push_back(m.hi);
    }
    p.series.insert(p.series.end(), {mean, lo, hi});
  }
  csv.commit();
  io::write_png(out + "/sweep_rest.png", p);
  return true;
}

}  // namespace

int run_sweep(const StudyOptions& opt) {
  const engine::StudyConfig c = engine::load_study_file(opt.config);
  if (c.sweep_axes.empty()) throw InputError(opt.config + ": no [sweep] with [[sweep.axis]] tables");
  const std::string out = opt.out_dir.empty() ? c.output_dir : opt.out_dir;
  const bool root = calib::process_group().is_root();
  fs::create_directories(out);
  std::optional<DirectoryLock> lock;
  if (root) lock.emplace(out);
  LiftingCylinderSpec base = c.test;
  for (const auto& [k, v] : c.sweep_set) engine::set_test_field(base, k, v);
  std::vector<std::string> names;
  for (const auto& a : c.sweep_axes) names.push_back(a.parameter);
  const std::vector<calib::BatchPoint> points = sweep_points(c);
  const std::size_t n = points.size();
  if (root)
    report::printf("demcal %s sweep %s -> %s: %zu points%s x %zu seeds (%s), estimator %s\n", DEMCAL_VERSION,
                   opt.config.c_str(), out.c_str(), n,
                   c.sweep_points.empty() ? "" : (" (from " + c.sweep_points_file + ")").c_str(), c.seeds.size(),
                   batch_layout(batch_settings(c)).c_str(), c.estimator.c_str());
  const LoggedBatch run =
      opt.redraw ? batch_from_table(points, names, c.seeds, out + "/sweep.csv", "aor_seed")
                 : run_logged_batch(points, names, c.text, batch_settings(c), out + "/sweep.log.h5", opt.resume,
                                    aor_point_evaluator(c, base, names, out, true), [](const calib::Evaluation& e) {
                                      const SampleStats m = sample_stats(e.values);
                                      char b[96];
                                      std::snprintf(b, sizeof b, "AoR %.2f +- %.2f deg (sd %.2f)", m.mean,
                                                    m.standard_error, m.sd);
                                      return std::string(b);
                                    });
  if (!root) return 0;
  const std::vector<calib::Evaluation>& done = run.by_index;
  // CSV (one row per point) and the plot: AoR against the first axis, one series per value of the others
  std::map<std::vector<double>, io::PlotSeries> series;
  write_sweep_table(out + "/sweep.csv", names, points, done, c.seeds);
  for (std::size_t i = 0; i < n; ++i) {
    const calib::Evaluation* e = &done[i];
    const calib::Estimate m = calib::estimate(e->values);
    std::vector<double> rest(points[i].x.begin() + 1, points[i].x.end());
    io::PlotSeries& s = series[rest];
    if (s.label.empty() && !rest.empty()) {
      std::vector<std::string> rn(names.begin() + 1, names.end());
      s.label = values_text(rn, rest);
    }
    s.x.push_back(points[i].x[0]);
    s.y.push_back(e->failed ? NAN : m.mean);
    s.yerr.push_back(std::isnan(m.lo) ? 0.0 : m.half_width());
  }
  io::LinePlot p;
  p.title = "angle of repose (" + c.estimator +
            "), lifting cylinder D = " + std::to_string(static_cast<int>(std::lround(c.test.diameter * 1e3))) + " mm";
  p.xlabel = names[0];
  p.ylabel = "AoR (deg): mean and 95 % interval of the mean over " + std::to_string(c.seeds.size()) + " seeds";
  for (auto& entry : series) {         // a list of points may come in any order: draw each series along x
    io::PlotSeries& s = entry.second;  // (a named reference: Clang 14 cannot capture a structured binding)
    std::vector<std::size_t> order(s.x.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
    io::PlotSeries sorted = s;
    for (std::size_t i = 0; i < order.size(); ++i)
      sorted.x[i] = s.x[order[i]], sorted.y[i] = s.y[order[i]], sorted.yerr[i] = s.yerr[order[i]];
    p.series.push_back(sorted);
  }
  io::write_png(out + "/sweep.png", p);
  const bool rest = write_rest_band(out, names, points, done);
  report::printf("wrote %s/sweep.csv, sweep.png%s; %d new evaluations in %s\n", out.c_str(),
                 rest ? " and the angle during the rest (sweep_rest.csv, .png)"
                      : " (no angle during the rest: these evaluations did not sample it)",
                 run.new_count, hms(run.seconds).c_str());
  return run.exit_status();
}

}  // namespace demcal::engine
