// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal calibrate <study with [[objective]] tables>`: the calibration engine (engine/joint_study.hpp)
// fits the [[parameter]] inputs to the weighted sum of the objectives, over one or several
// experiments. Outputs in the directory:
//   fit.log.h5         every evaluation the moment it finishes, with every measurement per seed
//                      and every term's misfit (resumable: --resume)
//   evaluations.csv    one row per evaluation: parameters, objective, each term's misfit and mean
//   objective.png      misfit per evaluation and best so far
//   result.toml        the fitted values, the terms at the best candidate, the stop reason
//   information.md/csv/png  where the information is: each part of a term (a PIV term's error per
//                      frame and zone) over the candidates against its realisation noise
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "engine/report.hpp"
#include "engine/batch_study.hpp"
#include "engine/runner.hpp"
#include "engine/output_dir.hpp"
#include "core/error.hpp"
#include "core/stats.hpp"
#include "engine/grid_fit.hpp"
#include "engine/search.hpp"
#include "engine/joint_study.hpp"
#include "io/evaluation_log.hpp"
#include "io/plot.hpp"
#include "io/toml_reader.hpp"
#include "version.hpp"
#include "core/replaced_file.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

std::string term_summary(const engine::JointStudy& s, const calib::Evaluation& e) {
  std::ostringstream o;
  o.precision(4);
  for (std::size_t i = 0; i < s.terms.size(); ++i) {
    const std::string tag = "term" + std::to_string(i + 1);
    const auto m = e.measurements.find(tag + "." + s.terms[i].objective->measurement());
    const auto f = e.measurements.find(tag + ".misfit");
    o << (i ? "; " : "") << s.terms[i].experiment << " " << s.terms[i].objective->measurement();
    if (m != e.measurements.end()) o << " " << sample_stats(m->second).mean;
    if (f != e.measurements.end() && !f->second.empty()) o << " (misfit " << f->second[0] << ")";
  }
  return o.str();
}

void write_csv(const std::string& path, const engine::JointStudy& s, const std::vector<std::string>& names,
               const std::vector<calib::Evaluation>& evs) {
  ReplacedFile f(path);
  f << "evaluation";
  for (const auto& n : names) f << "," << n;
  f << ",objective";
  for (std::size_t i = 0; i < s.terms.size(); ++i)
    f << ",term" << i + 1 << "_misfit,term" << i + 1 << "_mean_" << s.terms[i].objective->measurement();
  f << ",failed,wall_seconds\n";
  for (std::size_t k = 0; k < evs.size(); ++k) {
    const auto& e = evs[k];
    f << k + 1;
    for (double x : e.x) f << "," << x;
    f << "," << e.objective;
    for (std::size_t i = 0; i < s.terms.size(); ++i) {
      const std::string tag = "term" + std::to_string(i + 1);
      const auto m = e.measurements.find(tag + ".misfit");
      const auto v = e.measurements.find(tag + "." + s.terms[i].objective->measurement());
      f << "," << (m != e.measurements.end() && !m->second.empty() ? m->second[0] : NAN) << ","
        << (v != e.measurements.end() ? sample_stats(v->second).mean : NAN);
    }
    f << "," << e.failed << "," << e.wall_seconds << "\n";
  }
  f.commit();
}

void write_pictures(const std::string& out, const std::vector<calib::Evaluation>& evs) {
  io::LinePlot p;
  p.title = "joint calibration: weighted misfit per evaluation";
  p.xlabel = "evaluation";
  p.ylabel = "misfit (sum of weighted terms)";
  p.y_from_zero = true;
  io::PlotSeries so{"evaluation", {}, {}, {}, false, true}, sb{"best so far", {}, {}, {}, true, false};
  double best = INFINITY;
  for (std::size_t k = 0; k < evs.size(); ++k) {
    if (evs[k].failed) continue;
    best = std::min(best, evs[k].objective);
    so.x.push_back(k + 1), so.y.push_back(evs[k].objective);
    sb.x.push_back(k + 1), sb.y.push_back(best);
  }
  p.series = {so, sb};
  io::write_png(out + "/objective.png", p);
}

// Whether the fitted interval holds the study's known value (a twin's truth).
bool holds_known_value(const calib::MinimumFit& f, double known) { return f.lo <= known && known <= f.hi; }

// One parameter: the misfit against it (each evaluation with its noise bar), the fitted parabola
// over the values it used, the floor + 1.96 noise line, and the known value where one is given.
void write_grid_picture(const std::string& path, const std::string& name, const std::vector<calib::Evaluation>& evs,
                        const calib::MinimumFit& f, double known) {
  io::LinePlot p;
  p.title = "weighted misfit against " + name;
  p.xlabel = name;
  p.ylabel = "misfit (mean +- noise)";
  p.y_from_zero = true;
  io::PlotSeries pts{"evaluation", {}, {}, {}, false, true};
  for (const auto& e : evs) {
    if (e.failed || e.x.size() != 1) continue;
    const auto n = e.measurements.find("noise");
    pts.x.push_back(e.x[0]), pts.y.push_back(e.objective);
    pts.yerr.push_back(n != e.measurements.end() && !n->second.empty() ? n->second[0] : 0.0);
  }
  p.series = {pts};
  if (f.ok && f.c2 > 0) {
    char label[160];
    std::snprintf(label, sizeof label, "parabola: minimum %.4f, interval [%.4f, %.4f]%s", f.x, f.lo, f.hi,
                  f.identified ? "" : " (not identified)");
    io::PlotSeries q{label, {}, {}, {}, true, false};
    for (int i = 0; i <= 40; ++i) {  // over the values the parabola was fitted to
      const double x = f.x_lo + (f.x_hi - f.x_lo) * i / 40.0;
      q.x.push_back(x), q.y.push_back(f.c0 + f.c1 * x + f.c2 * x * x);
    }
    p.series.push_back(q);
    p.hlines = {{f.floor + 1.96 * f.noise, "floor + 1.96 noise", 0.0}};
  }
  if (std::isfinite(known) && !pts.y.empty()) {  // a vertical dashed line from 0 to the highest bar
    double top = 0;
    for (std::size_t i = 0; i < pts.y.size(); ++i) top = std::max(top, pts.y[i] + pts.yerr[i]);
    char label[96];
    std::snprintf(label, sizeof label, "known value %.4g (the data's truth)", known);
    io::PlotSeries k{label, {known, known}, {0.0, top}, {}, true, false};
    k.colour = 3, k.dashed = true;
    p.series.push_back(k);
  }
  io::write_png(path, p);
}

// What the one-parameter interval counts (issue 26): the simulations' part, each seed's own answer
// and their spread (the lab realisation's part), and how it would shrink with more lab tests or seeds.
void write_lab_part(ReplacedFile& f, const engine::JointStudy& s, const std::string& name,
                    const engine::GridFitResult& g) {
  const calib::RealisationSpread& l = g.lab;
  f << name << "_simulation_ci95 = [" << g.simulation_fit.lo << ", " << g.simulation_fit.hi << "]\n"
    << "lab_realisations = " << s.lab_realisations << "\n";
  if (s.lab_realisations == 0) {
    f << "lab_realisation_method = \"none: the lab's data treated as exact (lab_realisations = 0)\"\n";
    return;
  }
  f << "lab_realisation_method = \"each seed fitted alone to the lab data; their spread is a lab realisation's "
       "(calib/minimum_fit.hpp): h = t(K-1) sd sqrt(1/N + 1/K)\"\n";
  f << "seed_answers = [";
  for (std::size_t k = 0; k < l.answers.size(); ++k) f << (k ? ", " : "") << l.answers[k];
  f << "]\n";
  if (!(l.half >= 0)) return;
  f << "seed_answer_sd = " << l.sd << "\nlab_half_width = " << l.half << "\nplan_lab_realisations = [1, 2, 4, 8]\n"
    << "plan_half_width_by_lab_realisations = [";
  for (int n : {1, 2, 4, 8}) f << (n > 1 ? ", " : "") << l.planned_half_width(1.0, n);
  f << "]\nplan_seed_factor = [1, 2, 4]\nplan_half_width_by_seed_factor = [";
  for (int m : {1, 2, 4}) f << (m > 1 ? ", " : "") << l.planned_half_width(m, s.lab_realisations);
  f << "]\n";
}

void write_result(const std::string& path, const engine::JointStudy& s, const std::vector<std::string>& names,
                  const calib::CalibrationResult& r, const calib::Evaluation& best, const engine::GridFitResult* g) {
  const calib::MinimumFit* grid = g ? &g->fit : nullptr;
  ReplacedFile f(path);
  f.precision(10);
  f << "# demcal " << DEMCAL_VERSION << " calibrate " << s.source << "\n";
  if (grid) {  // one parameter: the fitted minimiser and the range the noise cannot tell from it
    f << names[0] << " = " << grid->x << "\n"
      << names[0] << "_ci95 = [" << grid->lo << ", " << grid->hi
      << "]\nidentified = " << (grid->identified ? "true" : "false") << "\nmisfit_floor = " << grid->floor
      << "\nmisfit_noise = " << grid->noise << "\nbest_evaluated = " << r.best_x[0]
      << "\nmethod = \"grid, then parabola minimisers; interval: fitted misfit within 1.96 noise of the minimum\"\n";
    if (!grid->note.empty()) f << "note = \"" << grid->note << "\"\n";
    if (!grid->identified)
      f << "answer = \"not identified by this measurement: " << names[0] << " anywhere in [" << grid->lo << ", "
        << grid->hi << "]\"\n";
    write_lab_part(f, s, names[0], *g);
    if (std::isfinite(s.known_value))
      f << "known_value = " << s.known_value
        << "\nknown_value_inside = " << (holds_known_value(*grid, s.known_value) ? "true" : "false") << "\n";
  } else {
    for (std::size_t k = 0; k < names.size(); ++k) f << names[k] << " = " << r.best_x[k] << "\n";
  }
  f << "objective = " << r.best_objective << "\nbest_misfit = " << r.best_objective
    << "\nevaluations = " << r.evaluations << "\nfailed = " << r.failed << "\nstop = \"" << r.stop_reason
    << "\"\nseeds = " << s.evaluation.seeds.size() << "\n";
  if (!s.note.empty()) f << "study_note = \"" << s.note << "\"\n";
  for (std::size_t i = 0; i < s.terms.size(); ++i) {
    const std::string tag = "term" + std::to_string(i + 1);
    const auto& t = s.terms[i];
    f << "\n[" << tag << "]\nkind = \"" << t.kind << "\"\nexperiment = \"" << t.experiment
      << "\"\nweight = " << t.weight << "\nformula = \"" << t.objective->describe() << "\"\n";
    const auto m = best.measurements.find(tag + ".misfit");
    const auto v = best.measurements.find(tag + "." + t.objective->measurement());
    if (m != best.measurements.end() && !m->second.empty()) f << "misfit = " << m->second[0] << "\n";
    if (v != best.measurements.end()) {
      const SampleStats st = sample_stats(v->second);
      f << t.objective->measurement() << "_mean = " << st.mean << "\n"
        << t.objective->measurement() << "_standard_error = " << st.standard_error << "\n";
    }
  }
  f.commit();
}

struct InformationRow {
  std::string term, part;
  double lo = INFINITY, hi = -INFINITY, noise = NAN, slope = NAN;
  std::vector<double> x, y;
};

// Every part of every term, from the evaluations' measurements: its range over the candidates, its
// noise (the median of the seeds' standard errors) and its slope against the first parameter.
std::vector<InformationRow> information_rows(const engine::JointStudy& s, const std::vector<calib::Evaluation>& evs) {
  std::vector<InformationRow> rows;
  for (std::size_t i = 0; i < s.terms.size(); ++i) {
    const std::string prefix = "term" + std::to_string(i + 1) + ".part.";
    std::map<std::string, InformationRow> by;
    std::map<std::string, std::vector<double>> noises;
    for (const auto& e : evs) {
      if (e.failed || e.x.empty()) continue;
      for (const auto& [key, v] : e.measurements) {
        if (key.rfind(prefix, 0) != 0 || v.empty()) continue;
        const std::string rest = key.substr(prefix.size());
        const bool per_seed = rest.size() > 9 && rest.compare(rest.size() - 9, 9, ".per_seed") == 0;
        const std::string part = per_seed ? rest.substr(0, rest.size() - 9) : rest;
        InformationRow& r = by[part];
        r.term = "term" + std::to_string(i + 1), r.part = part;
        if (per_seed) {
          const SampleStats st = sample_stats(v);
          if (std::isfinite(st.standard_error) && v.size() > 1) noises[part].push_back(st.standard_error);
        } else if (std::isfinite(v[0])) {
          r.lo = std::min(r.lo, v[0]), r.hi = std::max(r.hi, v[0]);
          r.x.push_back(e.x[0]), r.y.push_back(v[0]);
        }
      }
    }
    for (auto& [part, r] : by) {
      auto& n = noises[part];
      if (!n.empty()) {
        std::sort(n.begin(), n.end());
        r.noise = n.size() % 2 ? n[n.size() / 2] : 0.5 * (n[n.size() / 2 - 1] + n[n.size() / 2]);
      }
      if (r.x.size() >= 2) {
        double mx = 0, my = 0;
        for (std::size_t k = 0; k < r.x.size(); ++k) mx += r.x[k], my += r.y[k];
        mx /= r.x.size(), my /= r.y.size();
        double sxy = 0, sxx = 0;
        for (std::size_t k = 0; k < r.x.size(); ++k)
          sxy += (r.x[k] - mx) * (r.y[k] - my), sxx += (r.x[k] - mx) * (r.x[k] - mx);
        if (sxx > 0) r.slope = sxy / sxx;
      }
      if (std::isfinite(r.lo)) rows.push_back(r);
    }
  }
  return rows;
}

// information.png: one panel per zone, each frame's part error against the first parameter.
void write_information_panels(const std::string& out, const std::vector<InformationRow>& rows,
                              const std::vector<std::string>& names) {
  std::map<std::string, io::LinePlot> panels;
  for (const auto& r : rows) {
    const auto dot = r.part.find('.');
    const std::string zone = dot == std::string::npos ? r.part : r.part.substr(dot + 1);
    io::LinePlot& p = panels[r.term + " " + zone];
    if (p.title.empty()) {
      p.title = r.term + ": error in zone " + zone;
      p.xlabel = names[0];
      p.ylabel = "part error (normalised RMSE)";
      p.y_from_zero = true;
    }
    std::vector<std::size_t> order(r.x.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r.x[a] < r.x[b]; });
    io::PlotSeries ser{dot == std::string::npos ? r.part : r.part.substr(0, dot), {}, {}, {}, true, true};
    for (std::size_t k : order) ser.x.push_back(r.x[k]), ser.y.push_back(r.y[k]);
    p.series.push_back(ser);
  }
  std::vector<io::LinePlot> list;
  for (auto& [k, p] : panels) {
    std::sort(p.series.begin(), p.series.end(), [](const io::PlotSeries& a, const io::PlotSeries& b) {
      return a.label.size() != b.label.size() ? a.label.size() < b.label.size() : a.label < b.label;
    });
    list.push_back(p);
  }
  io::write_panels_png(out + "/information.png", list, static_cast<int>(std::min<std::size_t>(3, list.size())));
}

// Where the information is (issue 16 item 4): for every part of a term (a PIV term's error per
// frame and zone), how far it moves over the evaluated candidates against its realisation noise.
//   range = max - min over the evaluations of the ensemble's part error
//   noise = median over the evaluations of the standard error of the seeds' own part errors
//   slope = least-squares slope of the part error against the first parameter
// A part whose range is within its noise carries no information about the parameter.
void write_information(const std::string& out, const engine::JointStudy& s, const std::vector<std::string>& names,
                       const std::vector<calib::Evaluation>& evs) {
  std::vector<InformationRow> rows = information_rows(s, evs);
  if (rows.empty()) return;
  auto ratio = [](const InformationRow& r) { return r.noise > 0 ? (r.hi - r.lo) / r.noise : NAN; };
  std::stable_sort(rows.begin(), rows.end(), [&](const InformationRow& a, const InformationRow& b) {
    const double ra = ratio(a), rb = ratio(b);
    return (std::isfinite(ra) ? ra : -1) > (std::isfinite(rb) ? rb : -1);
  });
  ReplacedFile csv(out + "/information.csv");
  csv << "term,part,min,max,range,noise,range_over_noise,slope_per_" << names[0] << ",evaluations\n";
  ReplacedFile md(out + "/information.md");
  md << "# Where the information is\n\nMade by `demcal calibrate " << s.source << "` (demcal " << DEMCAL_VERSION
     << "). For each part of the misfit (a PIV term: the error of frame k in a zone: `gate` |x| below the first "
        "zone edge, `flanks` up to the second, `outside`), over the evaluated candidates: the range of the "
        "ensemble's part error, its noise (median standard error of the seeds' own part errors) and their ratio. "
        "A ratio near or below 2 says the part cannot tell the candidates apart; weight the parts that can "
        "(`frame_weights`, `zone_weights` of the [[objective]]).\n\n"
     << "| term | part | min | max | range / noise | slope per unit " << names[0] << " |\n|---|---|---|---|---|---|\n";
  report::printf("  where the information is (range over the candidates / noise; information.md):\n");
  for (const auto& r : rows) {
    csv << r.term << "," << r.part << "," << io::num(r.lo) << "," << io::num(r.hi) << "," << io::num(r.hi - r.lo) << ","
        << io::num(r.noise) << "," << io::num(ratio(r)) << "," << io::num(r.slope) << "," << r.x.size() << "\n";
    char line[200];
    std::snprintf(line, sizeof line, "| %s | %s | %.4g | %.4g | %.3g | %.3g |\n", r.term.c_str(), r.part.c_str(), r.lo,
                  r.hi, ratio(r), r.slope);
    md << line;
    report::printf("    %s %-16s %.4g .. %.4g  range/noise %.3g\n", r.term.c_str(), r.part.c_str(), r.lo, r.hi,
                   ratio(r));
  }
  write_information_panels(out, rows, names);
  csv.commit();
  md.commit();
}

}  // namespace

int run_joint_text(const StudyOptions& opt, const std::string& text) {
  return run_joint_study(engine::load_joint_study(text, opt.config), opt);
}

int run_joint_study(const engine::JointStudy& s, const StudyOptions& opt) {
  const std::string out = opt.out_dir.empty() ? s.output_dir : opt.out_dir;
  const DirectoryLock lock(out);
  const engine::Engine engine(s, out + "/packings");
  std::vector<std::string> names;
  for (const auto& p : s.parameters) names.push_back(p.name);
  report::printf("demcal %s calibrate %s -> %s\n  fit", DEMCAL_VERSION, s.source.c_str(), out.c_str());
  for (const auto& n : names) report::printf(" %s", n.c_str());
  report::printf(" to %zu objective(s) over %zu experiment(s); %zu seeds, %d at a time; %s, at most %d evaluations\n",
                 s.terms.size(), s.experiments.size(), s.evaluation.seeds.size(), engine.evaluator().concurrent_runs(),
                 s.optimiser.algorithm.c_str(), s.optimiser.max_evaluations);
  for (std::size_t i = 0; i < s.terms.size(); ++i)
    report::printf("  term %zu: %s x %s on %s\n", i + 1, io::num(s.terms[i].weight).c_str(),
                   s.terms[i].objective->describe().c_str(), s.terms[i].experiment.c_str());
  if (!s.note.empty()) report::printf("  note: %s\n", s.note.c_str());
  io::Hdf5EvaluationLog log(out + "/fit.log.h5", names, s.text, opt.resume);
  const auto t0 = std::chrono::steady_clock::now();
  const auto progress = [&](const calib::Progress& p) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report::printf("  [%d/%d]%s %s  ", p.index, p.max_evaluations, p.replayed ? " (from log)" : "",
                   values_text(names, p.evaluation->x).c_str());
    if (p.evaluation->failed)
      report::printf("FAILED: %s", p.evaluation->message.c_str());
    else
      report::printf("misfit %.4g  [%s]", p.evaluation->objective, term_summary(s, *p.evaluation).c_str());
    report::printf("  elapsed %s\n", hms(elapsed).c_str());
  };
  const auto objective = [&](const std::vector<double>& x) { return engine.evaluate(names, x); };
  const bool grid = s.optimiser.algorithm == "grid";
  const engine::SearchResult found =
      engine::search(s.parameters, {s.optimiser, s.grid_points, s.lab_realisations}, objective, log, progress);
  const calib::CalibrationResult& r = found.result;
  const engine::GridFitResult g = found.grid.value_or(engine::GridFitResult{});
  const calib::MinimumFit& mf = g.fit;
  const auto& evs = log.evaluations();
  if (r.evaluations > 0 && r.failed == r.evaluations) {
    report::eprintf("demcal: every one of the %d evaluations failed (the first: %s)\n", r.evaluations,
                    evs.front().message.c_str());
    return 3;
  }
  const calib::Evaluation* best = &evs.front();
  for (const auto& e : evs)
    if (!e.failed && e.x == r.best_x) best = &e;
  report::printf("  stopped: %s\n  best: %s  misfit %.4g  [%s]\n", r.stop_reason.c_str(),
                 values_text(names, r.best_x).c_str(), r.best_objective, term_summary(s, *best).c_str());
  if (grid)
    report::printf("  fitted: %s = %.4f, 95 %% interval [%.4f, %.4f]%s (misfit floor %.4g, noise %.2g; %s)\n",
                   names[0].c_str(), mf.x, mf.lo, mf.hi, mf.identified ? "" : " NOT IDENTIFIED", mf.floor, mf.noise,
                   mf.note.empty() ? "parabola through the evaluations nearest the best" : mf.note.c_str());
  if (grid && !mf.identified)
    report::printf("  answer: not identified by this measurement: %s anywhere in [%.4f, %.4f]\n", names[0].c_str(),
                   mf.lo, mf.hi);
  if (grid && s.lab_realisations > 0 && g.lab.half >= 0)
    report::printf(
        "  the interval counts the lab's own realisation: each of the %d seeds fitted alone gives sd %.4f, so "
        "+-%.4f (t %.2f, %d lab test(s)); the simulations alone give [%.4f, %.4f]\n",
        g.lab.seeds, g.lab.sd, g.lab.half, g.lab.t, s.lab_realisations, g.simulation_fit.lo, g.simulation_fit.hi);
  if (grid && std::isfinite(s.known_value))
    report::printf("  known value %s = %.4g: %s the interval\n", names[0].c_str(), s.known_value,
                   holds_known_value(mf, s.known_value) ? "inside" : "OUTSIDE");
  write_csv(out + "/evaluations.csv", s, names, evs);
  write_result(out + "/result.toml", s, names, r, *best, grid ? &g : nullptr);
  write_pictures(out, evs);
  write_information(out, s, names, evs);
  if (grid) write_grid_picture(out + "/misfit_vs_" + names[0] + ".png", names[0], evs, mf, s.known_value);
  log.close();
  report::printf("result: %s/result.toml (evaluations.csv, objective.png, fit.log.h5 beside it)\n", out.c_str());
  return 0;
}

}  // namespace demcal::engine
