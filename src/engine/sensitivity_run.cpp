// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal sensitivity <config>`: global sensitivity of a measured response to the parameters of
// [[sensitivity.parameter]] (designs and estimators in calib/sensitivity.hpp). The config is
// either a lifting-cylinder study (response: the angle of repose) or a sinkhole case (responses:
// T_c, or the void ratio of the packing, each point a full case run in points/point<N>/; or the
// PIV-field misfit of [calibrate], each point a drainage of its packing). Every design point is one evaluation of a
// batch (calib/batch: the points side by side on the cores, and across MPI ranks under mpirun), logged the moment it
// finishes in sensitivity.log.h5 (--resume runs only the missing points).
//
// Outputs in the directory: points.csv (every point: design, unit coordinates, values, response),
// morris.csv, sobol.csv, surrogate.csv (the quadratic surface: coefficients, leave-one-out error,
// its Sobol indices), sensitivity.md (the tables, the cost of each method, the command),
// morris.png and sobol.png (bar charts with the bootstrap intervals).
#include <optional>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "engine/report.hpp"
#include "engine/batch_study.hpp"
#include "engine/runner.hpp"
#include "engine/output_dir.hpp"
#include "engine/case_run.hpp"
#include "calib/sensitivity.hpp"
#include "core/error.hpp"
#include "engine/joint_study.hpp"
#include "core/stats.hpp"
#include "engine/sinkhole_case.hpp"
#include "io/csv_table.hpp"
#include "io/toml_reader.hpp"
#include "io/plot.hpp"
#include "version.hpp"
#include "core/replaced_file.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

std::string f3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string interval(const calib::Interval& i) { return std::isfinite(i.lo) ? f3(i.lo) + " .. " + f3(i.hi) : "-"; }

// What a test contributes to a sensitivity study; the rest is the same for every test.
struct SensitivityJob {
  const engine::SensitivitySettings* z = nullptr;
  std::string config_text;
  calib::BatchSettings batch;
  calib::PointEvaluator evaluate;
  std::string response = "AoR", unit = "deg";  // short name and unit of the response
  std::string description;                     // Markdown: what the response is, on what test
  std::vector<std::uint64_t> seeds;
};

// The points of a study: Morris trajectories first, then Saltelli's A, B, AB_i, then a listed file's
// points; each with its unit-cube coordinates and the design it belongs to.
struct Designs {
  calib::MorrisDesign morris;
  calib::SaltelliDesign saltelli;
  std::vector<std::vector<double>> unit;
  std::vector<std::string> design_of;
  std::vector<calib::BatchPoint> points;
};

Designs make_designs(const engine::SensitivitySettings& z) {
  const std::size_t k = z.parameters.size();
  Designs d;
  if (z.morris) {
    d.morris = calib::morris_design(k, z.trajectories, z.levels, z.design_seed);
    for (const auto& u : d.morris.unit) d.unit.push_back(u), d.design_of.push_back("morris");
  }
  if (z.sobol) {
    d.saltelli = calib::saltelli_design(k, z.samples);
    for (const auto& u : d.saltelli.unit) d.unit.push_back(u), d.design_of.push_back("saltelli");
  }
  for (const auto& x : z.points) {  // points = "points.csv": the user's list instead of the designs
    std::vector<double> u(k);
    for (std::size_t j = 0; j < k; ++j) u[j] = z.parameters[j].to_unit(x[j]);
    d.unit.push_back(u), d.design_of.push_back("list");
  }
  for (std::size_t i = 0; i < d.unit.size(); ++i) {
    std::vector<double> x(k);
    for (std::size_t j = 0; j < k; ++j) x[j] = z.parameters[j].from_unit(d.unit[i][j]);
    d.points.push_back({i, x});
  }
  return d;
}

void print_study_head(const StudyOptions& opt, const SensitivityJob& job, const std::string& out, const Designs& d) {
  const engine::SensitivitySettings& z = *job.z;
  const std::size_t k = z.parameters.size();
  report::printf("demcal %s sensitivity %s -> %s\n  response: %s\n", DEMCAL_VERSION, opt.config.c_str(), out.c_str(),
                 job.description.c_str());
  for (const auto& p : z.parameters)
    report::printf("  %s in [%g, %g]%s\n", p.name.c_str(), p.lo, p.hi, p.log ? " (log scale)" : "");
  if (z.morris)
    report::printf("  Morris: %d trajectories x (%zu + 1) = %zu runs, %d levels, step %.3f of each range\n",
                   z.trajectories, k, d.morris.unit.size(), z.levels, d.morris.delta);
  if (z.sobol)
    report::printf("  Sobol (Saltelli): N = %zu x (%zu + 2) = %zu runs\n", z.samples, k, d.saltelli.unit.size());
  if (!z.points.empty())
    report::printf("  %zu listed points (%s), analysed by a quadratic response surface\n", z.points.size(),
                   z.points_file.c_str());
  report::printf("  %zu points x %zu seed%s (%s)\n", d.points.size(), job.seeds.size(), job.seeds.size() > 1 ? "s" : "",
                 batch_layout(job.batch).c_str());
}

void write_points_csv(const std::string& path, const SensitivityJob& job, const std::vector<std::string>& names,
                      const Designs& d, const LoggedBatch& run, const std::vector<double>& y) {
  ReplacedFile f(path);
  f << "point,design";
  for (const auto& n : names) f << ",u_" << n;
  for (const auto& n : names) f << "," << n;
  for (auto s : job.seeds) f << ",value_seed" << s;
  f << ",response,failed,wall_seconds\n";
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    const auto& e = run.by_index[i];
    f << i + 1 << "," << d.design_of[i];
    for (double u : d.unit[i]) f << "," << io::exact(u);
    for (double x : d.points[i].x) f << "," << io::exact(x);
    for (std::size_t s = 0; s < job.seeds.size(); ++s) f << "," << io::exact(s < e.values.size() ? e.values[s] : NAN);
    f << "," << io::exact(y[i]) << "," << e.failed << "," << io::exact(e.wall_seconds) << "\n";
  }
  f.commit();
}

// What the analysis sections share: the study, its designs and responses, and the report being written.
struct Analysis {
  const engine::SensitivitySettings& z;
  const std::vector<std::string>& names;
  const Designs& d;
  const std::vector<double>& y;
  const std::vector<std::vector<double>>& per_seed;  // each point's response per seed (NaN: failed)
  const std::string& out;
  std::string R, U, ci;  // the response's short name and unit; "95 %"
  std::ostringstream& md;
  io::BarChart& sobol_chart;
};

void morris_section(Analysis& a) {
  const auto& z = a.z;
  const auto& morris = a.d.morris;
  const std::size_t k = a.names.size();
  const std::vector<double> ym(a.y.begin(), a.y.begin() + static_cast<long>(morris.unit.size()));
  const auto m = calib::morris_indices(morris, k, ym, z.bootstrap, z.confidence, z.design_seed + 1);
  const std::vector<std::vector<double>> ps(a.per_seed.begin(),
                                            a.per_seed.begin() + static_cast<long>(morris.unit.size()));
  const auto noise = calib::morris_noise(morris, k, ps, m, z.confidence, z.design_seed + 3);
  ReplacedFile f(a.out + "/morris.csv");
  f << "parameter,mu,mu_star,mu_star_ci_lo,mu_star_ci_hi,sigma,effects,noise_mu_star,noise_threshold,"
       "distinguishable\n";
  a.md << "\n## Morris elementary effects\n\n"
       << z.trajectories << " trajectories x (" << k << " + 1) = " << morris.unit.size() << " runs, " << z.levels
       << " levels, step " << f3(morris.delta) << " of each range. EE = change of the " << a.R
       << " over the full range of the parameter (" << a.U << "). " << a.ci
       << " interval of mu* by bootstrap over the trajectories (" << z.bootstrap << " resamples). "
       << "Replicate noise: the mu* that noise alone gives (each effect's noise from its per-seed effects, "
       << "calib/sensitivity.hpp), and the " << a.ci << " quantile of that noise's mu*: an input whose mu* is "
       << "below it is not distinguishable from the noise of the seeds (needs 2 or more seeds per point).\n\n"
       << "| parameter | mu (" << a.U << ") | mu* (" << a.U << ") | mu* " << a.ci << " interval | sigma (" << a.U
       << ") | effects | noise mu* | noise " << a.ci << " quantile | distinguishable from the noise |\n"
       << "|---|---|---|---|---|---|---|---|---|\n";
  report::printf("\nMorris (%zu runs): parameter, mu, mu*, [%s interval], sigma (%s over the full range)\n",
                 morris.unit.size(), a.ci.c_str(), a.U.c_str());
  // the usual mu*-sigma plane: one marker per parameter (mu* with its bootstrap interval as a
  // bar along x is in morris.csv), and the line sigma = mu* (above it: non-linear or interacting)
  io::LinePlot plane;
  plane.title = "Morris elementary effects of the " + a.R + " (" + std::to_string(morris.unit.size()) + " runs)";
  plane.xlabel = "mu* (" + a.U + " over the parameter's range)";
  plane.ylabel = "sigma (" + a.U + ")";
  plane.y_from_zero = true;
  double top = 0;
  for (std::size_t j = 0; j < k; ++j) {
    const auto& n = a.names[j];
    const bool known = noise[j].effects > 0;
    const char* verdict = !known ? "unknown (one seed)" : noise[j].distinguishable ? "yes" : "no";
    f << n << "," << m[j].mu << "," << m[j].mu_star << "," << m[j].mu_star_ci.lo << "," << m[j].mu_star_ci.hi << ","
      << m[j].sigma << "," << m[j].effects << "," << noise[j].noise_mu_star << "," << noise[j].noise_threshold << ","
      << (known ? (noise[j].distinguishable ? "1" : "0") : "nan") << "\n";
    a.md << "| " << n << " | " << f3(m[j].mu) << " | " << f3(m[j].mu_star) << " | " << interval(m[j].mu_star_ci)
         << " | " << f3(m[j].sigma) << " | " << m[j].effects << " | " << f3(noise[j].noise_mu_star) << " | "
         << f3(noise[j].noise_threshold) << " | " << verdict << " |\n";
    report::printf("  %-22s %8.3f %8.3f [%s] %8.3f  noise %8.3f (%s quantile %.3f): %s\n", n.c_str(), m[j].mu,
                   m[j].mu_star, interval(m[j].mu_star_ci).c_str(), m[j].sigma, noise[j].noise_mu_star, a.ci.c_str(),
                   noise[j].noise_threshold, verdict);
    plane.series.push_back({n + " (mu* " + a.ci + " [" + f3(m[j].mu_star_ci.lo) + ", " + f3(m[j].mu_star_ci.hi) + "])",
                            {m[j].mu_star},
                            {m[j].sigma},
                            {},
                            false,
                            true,
                            static_cast<int>(j)});
    top = std::max({top, m[j].mu_star_ci.hi, m[j].sigma, known ? noise[j].noise_threshold : 0.0});
  }
  // each input's noise quantile of mu* as a dashed vertical in its colour: a marker left of its
  // line is not distinguishable from the seeds' noise
  bool any_noise = false;
  for (std::size_t j = 0; j < k; ++j) {
    if (noise[j].effects == 0) continue;
    plane.series.push_back({any_noise ? "" : "noise " + a.ci + " quantile of mu* (dashed, in each input's colour)",
                            {noise[j].noise_threshold, noise[j].noise_threshold},
                            {0.0, top},
                            {},
                            true,
                            false,
                            static_cast<int>(j),
                            true});
    any_noise = true;
  }
  plane.series.push_back({"sigma = mu*", {0.0, top}, {0.0, top}, {}, true, false, static_cast<int>(k)});
  io::write_png(a.out + "/morris.png", plane);
  f.commit();
}

void sobol_section(Analysis& a) {
  const auto& z = a.z;
  const auto& saltelli = a.d.saltelli;
  const std::size_t k = a.names.size();
  const std::vector<double> ys(a.y.begin() + static_cast<long>(z.morris ? a.d.morris.unit.size() : 0), a.y.end());
  const auto s = calib::sobol_indices(saltelli, ys, z.bootstrap, z.confidence, z.design_seed + 2);
  ReplacedFile f(a.out + "/sobol.csv");
  const std::vector<std::vector<double>> ps(a.per_seed.begin() + static_cast<long>(a.y.size() - ys.size()),
                                            a.per_seed.end());
  const double floor = calib::sobol_noise_floor(ps, s.variance);
  f << "parameter,first_order,first_ci_lo,first_ci_hi,total,total_ci_lo,total_ci_hi,noise_floor,first_distinguishable,"
       "total_distinguishable\n";
  a.md << "\n## Sobol indices (Saltelli sampling)\n\nN = " << z.samples << ", " << saltelli.unit.size() << " runs; "
       << s.rows_used << " of " << z.samples << " rows complete. Mean " << a.R << " " << f3(s.mean) << " " << a.U
       << ", variance " << f3(s.variance) << " " << a.U << "^2. First order: Saltelli (2010); total: Jansen (1999); "
       << a.ci << " percentile bootstrap over the rows (" << z.bootstrap << " resamples). Replicate noise: "
       << (std::isnan(floor) ? std::string("unknown (one seed per point)")
                             : "mean squared standard error of the points' means / variance = " + f3(floor) +
                                   ", the ST that noise alone gives (calib/sensitivity.hpp)")
       << "; distinguishable: S1's interval excludes 0, ST's lies above the noise floor.\n\n"
       << "| parameter | S1 | S1 " << a.ci << " | ST | ST " << a.ci
       << " | distinguishable from the noise (S1, ST) |\n|---|---|---|---|---|---|\n";
  report::printf("\nSobol (%zu runs, %zu complete rows): parameter, S1 [interval], ST [interval]\n",
                 saltelli.unit.size(), s.rows_used);
  io::BarSeries s1{"S1 (Saltelli, " + a.ci + ")", {}, {}, {}}, st{"ST (Jansen, " + a.ci + ")", {}, {}, {}};
  for (std::size_t j = 0; j < k; ++j) {
    const auto& q = s.indices[j];
    const auto& n = a.names[j];
    const bool s1_yes = q.first_ci.lo > 0 || q.first_ci.hi < 0;
    const bool st_yes = !std::isnan(floor) && q.total_ci.lo > floor;
    f << n << "," << q.first << "," << q.first_ci.lo << "," << q.first_ci.hi << "," << q.total << "," << q.total_ci.lo
      << "," << q.total_ci.hi << "," << floor << "," << s1_yes << ","
      << (std::isnan(floor) ? "nan"
          : st_yes          ? "1"
                            : "0")
      << "\n";
    a.md << "| " << n << " | " << f3(q.first) << " | " << interval(q.first_ci) << " | " << f3(q.total) << " | "
         << interval(q.total_ci) << " | " << (s1_yes ? "yes" : "no") << ", "
         << (std::isnan(floor) ? "unknown"
             : st_yes          ? "yes"
                               : "no")
         << " |\n";
    report::printf("  %-22s %7.3f [%s] %7.3f [%s]\n", n.c_str(), q.first, interval(q.first_ci).c_str(), q.total,
                   interval(q.total_ci).c_str());
    s1.value.push_back(q.first), s1.lo.push_back(q.first_ci.lo), s1.hi.push_back(q.first_ci.hi);
    st.value.push_back(q.total), st.lo.push_back(q.total_ci.lo), st.hi.push_back(q.total_ci.hi);
  }
  a.sobol_chart.series = {s1, st};
  f.commit();
}

void surrogate_section(Analysis& a) {
  const std::size_t k = a.names.size();
  const auto& names = a.names;
  try {
    const calib::QuadraticSurface q = calib::fit_quadratic(a.d.unit, a.y);
    const calib::SobolResult qs = calib::sobol_of_function(k, 1 << 14, q);
    ReplacedFile f(a.out + "/surrogate.csv");
    f << "term,coefficient\n";
    std::vector<std::string> terms{"1"};
    for (const auto& n : names) terms.push_back("u_" + n);
    for (std::size_t i = 0; i < k; ++i)
      for (std::size_t j = i; j < k; ++j) terms.push_back("u_" + names[i] + "*u_" + names[j]);
    for (std::size_t t = 0; t < terms.size(); ++t) f << terms[t] << "," << q.coef[t] << "\n";
    a.md << "\n## Quadratic response surface\n\nFitted to all " << q.points
         << " successful points on the unit cube (u = 0 at lo, 1 at hi"
         << (std::any_of(a.z.parameters.begin(), a.z.parameters.end(), [](const auto& p) { return p.log; })
                 ? "; log-scaled parameters geometrically"
                 : "")
         << "): " << terms.size() << " coefficients (surrogate.csv). Fit RMSE " << f3(q.fit_rmse) << " " << a.U
         << "; leave-one-out RMSE " << f3(q.loo_rmse) << " " << a.U << "; Q^2 = " << f3(q.q2)
         << ". Sobol indices of the surface (Saltelli, N = 16384 on the surface, no simulations):\n\n"
         << "| parameter | S1 (surface) | ST (surface) |\n|---|---|---|\n";
    report::printf("\nquadratic surface over %zu points: fit RMSE %.4g %s, leave-one-out RMSE %.4g %s, Q^2 %.3f\n",
                   q.points, q.fit_rmse, a.U.c_str(), q.loo_rmse, a.U.c_str(), q.q2);
    io::BarSeries s1{"S1 (quadratic surface)", {}, {}, {}}, st{"ST (quadratic surface)", {}, {}, {}};
    for (std::size_t j = 0; j < k; ++j) {
      a.md << "| " << names[j] << " | " << f3(qs.indices[j].first) << " | " << f3(qs.indices[j].total) << " |\n";
      report::printf("  %-22s S1 %.3f  ST %.3f (surface)\n", names[j].c_str(), qs.indices[j].first,
                     qs.indices[j].total);
      s1.value.push_back(qs.indices[j].first), st.value.push_back(qs.indices[j].total);
    }
    a.sobol_chart.series.push_back(s1), a.sobol_chart.series.push_back(st);
    f << "loo_rmse," << q.loo_rmse << "\nq2," << q.q2 << "\nfit_rmse," << q.fit_rmse << "\n";
    f.commit();
  } catch (const InputError& e) {
    a.md << "\n## Quadratic response surface\n\nNot fitted: " << e.what() << "\n";
    report::printf("\nquadratic surface not fitted: %s\n", e.what());
  }
}

int run_sensitivity(const StudyOptions& opt, const SensitivityJob& job, const std::string& out) {
  const engine::SensitivitySettings& z = *job.z;
  const bool root = calib::process_group().is_root();
  fs::create_directories(out);
  std::optional<DirectoryLock> lock;
  if (root) lock.emplace(out);
  std::vector<std::string> names;
  for (const auto& p : z.parameters) names.push_back(p.name);
  const std::string R = job.response, U = job.unit;
  const Designs d = make_designs(z);
  const auto& points = d.points;
  if (root) print_study_head(opt, job, out, d);
  const LoggedBatch run = opt.redraw
                              ? batch_from_table(points, names, job.seeds, out + "/points.csv", "value_seed")
                              : run_logged_batch(points, names, job.config_text, job.batch, out + "/sensitivity.log.h5",
                                                 opt.resume, job.evaluate, [&](const calib::Evaluation& e) {
                                                   char b[64];
                                                   std::snprintf(b, sizeof b, "%s %.4g %s", R.c_str(),
                                                                 sample_stats(e.values).mean, U.c_str());
                                                   return std::string(b);
                                                 });
  if (!root) return 0;

  std::vector<double> y(points.size(), NAN);
  std::vector<std::vector<double>> per_seed(points.size());
  std::size_t failed = 0;
  double wall = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& e = run.by_index[i];
    wall += e.wall_seconds;
    if (e.failed)
      ++failed;
    else
      y[i] = sample_stats(e.values).mean, per_seed[i] = e.values;
  }
  write_points_csv(out + "/points.csv", job, names, d, run, y);

  std::ostringstream md;
  md << "# " << R << " sensitivity: " << opt.config << "\n\n"
     << "Made by `demcal sensitivity " << opt.config << " -o " << out << "` (demcal " << DEMCAL_VERSION << ").\n\n"
     << "Response: " << job.description << ".\n\n"
     << "| parameter | lo | hi | scale |\n|---|---|---|---|\n";
  for (const auto& p : z.parameters)
    md << "| " << p.name << " | " << p.lo << " | " << p.hi << " | " << (p.log ? "log" : "linear") << " |\n";
  md << "\n"
     << points.size() << " simulations (" << failed << " failed), " << run.new_count << " run now; "
     << "sum of evaluation wall times " << hms(wall)
     << (opt.redraw ? " (read back from points.csv by --redraw; the run's elapsed time is in its terminal output)"
                    : ", elapsed " + hms(run.seconds) + " (" + batch_layout(job.batch) + ")")
     << ".\n";
  if (!z.points.empty())
    md << "\nThe points are the " << z.points.size() << " listed in `" << z.points_file
       << "` (no Morris or Saltelli design); they are analysed by the quadratic response surface below.\n";
  io::BarChart sc;
  sc.title = "Sobol indices of the " + R;
  sc.ylabel = "share of the " + R + " variance";
  sc.categories = names;
  Analysis a{
      z,  names, d, y, per_seed, out, R, U, std::to_string(static_cast<int>(std::lround(z.confidence * 100))) + " %",
      md, sc};
  if (z.morris) morris_section(a);
  if (z.sobol) sobol_section(a);
  if (z.surrogate) surrogate_section(a);
  if (!sc.series.empty()) io::write_bar_png(out + "/sobol.png", sc);
  {
    ReplacedFile f(out + "/sensitivity.md");
    f << md.str();
    f.commit();
  }
  report::printf("\nwrote %s/sensitivity.md, points.csv%s%s%s; %d new evaluations in %s\n", out.c_str(),
                 z.morris ? ", morris.csv/png" : "", z.sobol ? ", sobol.csv" : "",
                 sc.series.empty() ? "" : ", sobol.png", run.new_count, hms(run.seconds).c_str());
  return run.exit_status();
}

// The lifting-cylinder front end: a study file with [sensitivity]; response the angle of repose.
int aor_sensitivity(const StudyOptions& opt) {
  const engine::StudyConfig c = engine::load_study_file(opt.config);
  if (!c.sensitivity.present) throw InputError(opt.config + ": no [sensitivity] table (see engine/study_config.hpp)");
  experiments::LiftingCylinderSpec base = c.test;
  for (const auto& [key, v] : c.sensitivity.set) engine::set_test_field(base, key, v);
  std::vector<std::string> names;
  for (const auto& p : c.sensitivity.parameters) names.push_back(p.name);
  const std::string out = opt.out_dir.empty() ? c.output_dir : opt.out_dir;
  SensitivityJob job;
  job.z = &c.sensitivity;
  job.config_text = c.text;
  job.batch = batch_settings(c);
  job.evaluate = aor_point_evaluator(c, base, names, out, false);
  job.seeds = c.seeds;
  std::ostringstream d;
  d << "angle of repose (" << c.estimator << " estimator), mean over seeds";
  for (auto s : c.seeds) d << " " << s;
  d << ", lifting cylinder D = " << c.test.diameter * 1e3 << " mm, fill " << c.test.fill_height * 1e3
    << " mm, S = " << c.test.scale << ". Every point uses the same packing seeds (common random numbers), so a "
    << "difference between two points is the parameters' effect plus the part of the seed noise that does not cancel";
  job.description = d.str();
  return run_sensitivity(opt, job, out);
}

// The sinkhole front end: a case file with [sensitivity]; each point runs the case (packing only
// for the void ratio) in points/point<N>/ and reads its summary.
int sinkhole_sensitivity(const StudyOptions& opt, const std::string& text) {
  const engine::SinkholeCase c = engine::load_sinkhole_case(text, opt.config);
  if (!c.sensitivity.present) throw InputError(opt.config + ": no [sensitivity] table (see engine/study_config.hpp)");
  const engine::SensitivitySettings& z = c.sensitivity;
  const std::string out = opt.out_dir.empty() ? c.directory + "_sensitivity" : opt.out_dir;
  const bool void_ratio = z.response == "void_ratio", misfit = z.response == "piv_misfit";
  std::vector<std::string> names;
  for (const auto& p : z.parameters) names.push_back(p.name);
  SensitivityJob job;
  job.z = &z;
  job.config_text = text;
  job.batch.slots = z.parallel_runs;
  job.batch.threads_per_evaluation = z.threads_per_run;
  job.seeds = {c.spec.seed};
  job.response = void_ratio ? "void ratio" : "T_c";
  job.unit = void_ratio ? "-" : "s";
  job.description = void_ratio ? "void ratio of the core region of the prepared packing (sinkhole case " + c.name +
                                     ", seed " + std::to_string(c.spec.seed) + " at every point)"
                               : "critical time T_c after the gate opened (sinkhole case " + c.name + ", seed " +
                                     std::to_string(c.spec.seed) + " at every point)";
  const int threads = z.threads_per_run;
  if (misfit) {
    if (!c.calibrate.present)
      throw InputError(opt.config +
                       ": response \"piv_misfit\" needs a [calibrate] table (the measured fields and the packing)");
    auto study = std::make_shared<const engine::JointStudy>(engine::case_calibration_study(c, threads, z.set));
    auto model = std::make_shared<const engine::Engine>(*study, "");
    job.response = "PIV misfit";
    job.unit = "-";
    job.description =
        "misfit (normalised RMSE, objectives/piv_field) between the measured fields of [calibrate] and the DEM "
        "fields of a drainage of " +
        c.calibrate.packing + " (sinkhole case " + c.name + ")";
    job.evaluate = [study, model, names](const calib::BatchPoint& p) {
      calib::Evaluation e = model->evaluate(names, p.x);
      e.values = {e.objective};
      return e;
    };
    return run_sensitivity(opt, job, out);
  }
  job.evaluate = [c, names, out, void_ratio, threads](const calib::BatchPoint& p) {
    engine::SinkholeCase pc = c;
    for (const auto& [key, v] : c.sensitivity.set) engine::set_spec_field(pc.spec, key, v);
    for (std::size_t k = 0; k < names.size(); ++k) engine::set_spec_field(pc.spec, names[k], p.x[k]);
    pc.render = {};
    pc.calibrate = {};
    const fs::path dir = fs::path(out) / "points" / ("point" + std::to_string(p.index + 1));
    CaseRunOptions ro;
    ro.out_dir = dir.string();
    ro.quiet = true;
    ro.threads = threads;
    ro.packing_only = void_ratio;
    ro.resume = fs::exists(dir / "packing.h5") || fs::exists(dir / "packing_fit.log.h5");
    fs::remove(dir / "summary.toml");
    if (run_sinkhole_case(pc, ro) != 0) throw SimulationError("the case run failed", 0);
    const fs::path sum = dir / (void_ratio ? "packing_summary.toml" : "summary.toml");
    const toml::table t = toml::parse_file(sum.string());
    const double v = t[void_ratio ? "void_ratio_core" : "critical_time_s"].value_or(NAN);
    calib::Evaluation e;
    e.seeds = {c.spec.seed};
    e.values = {v};
    if (std::isnan(v))
      e.failed = true, e.message = void_ratio ? "no void ratio" : "T_c not reached before the drainage stopped";
    e.objective = v;
    return e;
  };
  return run_sensitivity(opt, job, out);
}

}  // namespace

int run_sensitivity(const StudyOptions& opt) {
  const std::string text = io::read_config_file(opt.config);
  if (engine::is_sinkhole_case(text)) return sinkhole_sensitivity(opt, text);
  return aor_sensitivity(opt);
}

}  // namespace demcal::engine
