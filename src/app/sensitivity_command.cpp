// `demcal sensitivity <study.toml>`: global sensitivity of the angle of repose to the parameters of
// [[sensitivity.parameter]] on the lifting-cylinder test (designs and estimators in
// calib/sensitivity.hpp). Every design point is one evaluation of a batch (calib/batch: the points
// side by side on the cores, and across MPI ranks under mpirun), logged the moment it finishes in
// sensitivity.log.h5 (--resume runs only the missing points).
//
// Outputs in the directory: points.csv (every point: design, unit coordinates, values, response),
// morris.csv, sobol.csv, surrogate.csv (the quadratic surface: coefficients, leave-one-out error,
// its Sobol indices), sensitivity.md (the tables, the cost of each method, the command),
// morris.png and sobol.png (bar charts with the bootstrap intervals).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/batch_study.hpp"
#include "app/commands.hpp"
#include "calib/sensitivity.hpp"
#include "core/error.hpp"
#include "core/stats.hpp"
#include "io/plot.hpp"
#include "version.hpp"

namespace demcal::app {

namespace fs = std::filesystem;

namespace {

std::string f3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

std::string interval(const calib::Interval& i) { return std::isfinite(i.lo) ? f3(i.lo) + " .. " + f3(i.hi) : "-"; }

}  // namespace

int sensitivity_command(const StudyOptions& opt) {
  const io::StudyConfig c = io::load_study_file(opt.config);
  const io::SensitivitySettings& z = c.sensitivity;
  if (!z.present) throw InputError(opt.config + ": no [sensitivity] table (see src/io/study_config.hpp)");
  const std::string out = opt.out_dir.empty() ? c.output_dir : opt.out_dir;
  const bool root = calib::process_group().is_root();
  fs::create_directories(out);
  const std::size_t k = z.parameters.size();
  std::vector<std::string> names;
  for (const auto& p : z.parameters) names.push_back(p.name);
  experiments::LiftingCylinderSpec base = c.test;
  for (const auto& [key, v] : z.set) io::set_test_field(base, key, v);

  // the designs: Morris points first, then Saltelli's A, B, AB_i
  calib::MorrisDesign morris;
  calib::SaltelliDesign saltelli;
  std::vector<std::vector<double>> unit;
  std::vector<std::string> design_of;
  if (z.morris) {
    morris = calib::morris_design(k, z.trajectories, z.levels, z.design_seed);
    for (const auto& u : morris.unit) unit.push_back(u), design_of.push_back("morris");
  }
  if (z.sobol) {
    saltelli = calib::saltelli_design(k, z.samples);
    for (const auto& u : saltelli.unit) unit.push_back(u), design_of.push_back("saltelli");
  }
  std::vector<calib::BatchPoint> points;
  for (std::size_t i = 0; i < unit.size(); ++i) {
    std::vector<double> x(k);
    for (std::size_t j = 0; j < k; ++j) x[j] = z.parameters[j].from_unit(unit[i][j]);
    points.push_back({i, x});
  }
  if (root) {
    std::printf("demcal %s sensitivity %s -> %s\n", DEMCAL_VERSION, opt.config.c_str(), out.c_str());
    std::printf("  response: AoR (%s estimator, mean over %zu seed%s) of the lifting cylinder D = %.0f mm\n",
                c.estimator.c_str(), c.seeds.size(), c.seeds.size() > 1 ? "s" : "", c.test.diameter * 1e3);
    for (const auto& p : z.parameters)
      std::printf("  %s in [%g, %g]%s\n", p.name.c_str(), p.lo, p.hi, p.log ? " (log scale)" : "");
    if (z.morris)
      std::printf("  Morris: %d trajectories x (%zu + 1) = %zu runs, %d levels, step %.3f of each range\n",
                  z.trajectories, k, morris.unit.size(), z.levels, morris.delta);
    if (z.sobol)
      std::printf("  Sobol (Saltelli): N = %zu x (%zu + 2) = %zu runs\n", z.samples, k, saltelli.unit.size());
    std::printf("  %zu points x %zu seed%s (%s)\n", points.size(), c.seeds.size(), c.seeds.size() > 1 ? "s" : "",
                batch_layout(c).c_str());
  }
  const LoggedBatch run = run_logged_batch(points, names, c, out + "/sensitivity.log.h5", opt.resume,
                                           aor_point_evaluator(c, base, names, out, false),
                                           [](const calib::Evaluation& e) {
                                             const SampleStats m = sample_stats(e.values);
                                             char b[64];
                                             std::snprintf(b, sizeof b, "AoR %.2f deg", m.mean);
                                             return std::string(b);
                                           });
  if (!root) return 0;

  std::vector<double> y(points.size(), NAN);
  std::size_t failed = 0;
  double wall = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& e = run.by_index[i];
    wall += e.wall_seconds;
    if (e.failed) ++failed;
    else y[i] = sample_stats(e.values).mean;
  }
  {
    std::ofstream f(out + "/points.csv");
    f << "point,design";
    for (const auto& n : names) f << ",u_" << n;
    for (const auto& n : names) f << "," << n;
    for (auto s : c.seeds) f << ",aor_seed" << s;
    f << ",aor_mean_deg,failed,wall_seconds\n";
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto& e = run.by_index[i];
      f << i + 1 << "," << design_of[i];
      for (double u : unit[i]) f << "," << u;
      for (double x : points[i].x) f << "," << x;
      for (std::size_t s = 0; s < c.seeds.size(); ++s) f << "," << (s < e.values.size() ? e.values[s] : NAN);
      f << "," << y[i] << "," << e.failed << "," << e.wall_seconds << "\n";
    }
  }

  std::ostringstream md;
  md << "# AoR sensitivity: " << opt.config << "\n\n"
     << "Made by `demcal sensitivity " << opt.config << " -o " << out << "` (demcal " << DEMCAL_VERSION << ").\n\n"
     << "Response: angle of repose (" << c.estimator << " estimator), mean over seeds";
  for (auto s : c.seeds) md << " " << s;
  md << ", lifting cylinder D = " << c.test.diameter * 1e3 << " mm, fill " << c.test.fill_height * 1e3
     << " mm, S = " << c.test.scale << ". Every point uses the same packing seeds (common random numbers), so a "
     << "difference between two points is the parameters' effect plus the part of the seed noise that does not cancel.\n\n"
     << "| parameter | lo | hi | scale |\n|---|---|---|---|\n";
  for (const auto& p : z.parameters) md << "| " << p.name << " | " << p.lo << " | " << p.hi << " | " << (p.log ? "log" : "linear") << " |\n";
  md << "\n" << points.size() << " simulations (" << failed << " failed), " << run.new_count << " run now; "
     << "sum of evaluation wall times " << hms(wall) << ", elapsed " << hms(run.seconds) << " (" << batch_layout(c)
     << ").\n";

  const int B = z.bootstrap;
  const double conf = z.confidence;
  const std::string ci = std::to_string(static_cast<int>(std::lround(conf * 100))) + " %";
  if (z.morris) {
    const std::vector<double> ym(y.begin(), y.begin() + static_cast<long>(morris.unit.size()));
    const auto m = calib::morris_indices(morris, k, ym, B, conf, z.design_seed + 1);
    std::ofstream f(out + "/morris.csv");
    f << "parameter,mu_deg,mu_star_deg,mu_star_ci_lo,mu_star_ci_hi,sigma_deg,effects\n";
    md << "\n## Morris elementary effects\n\n" << z.trajectories << " trajectories x (" << k << " + 1) = "
       << morris.unit.size() << " runs, " << z.levels << " levels, step " << f3(morris.delta)
       << " of each range. EE = change of the AoR over the full range of the parameter (deg). " << ci
       << " interval of mu* by bootstrap over the trajectories (" << B << " resamples).\n\n"
       << "| parameter | mu (deg) | mu* (deg) | mu* " << ci << " interval | sigma (deg) | effects |\n|---|---|---|---|---|---|\n";
    std::printf("\nMorris (%zu runs): parameter, mu, mu*, [%s interval], sigma (deg over the full range)\n",
                morris.unit.size(), ci.c_str());
    io::BarChart bc;
    bc.title = "Morris elementary effects of the AoR (" + std::to_string(morris.unit.size()) + " runs)";
    bc.ylabel = "deg over the parameter's range";
    bc.categories = names;
    io::BarSeries ms{"mu* (" + ci + " bootstrap)", {}, {}, {}}, ss{"sigma", {}, {}, {}};
    for (std::size_t j = 0; j < k; ++j) {
      f << names[j] << "," << m[j].mu << "," << m[j].mu_star << "," << m[j].mu_star_ci.lo << "," << m[j].mu_star_ci.hi
        << "," << m[j].sigma << "," << m[j].effects << "\n";
      md << "| " << names[j] << " | " << f3(m[j].mu) << " | " << f3(m[j].mu_star) << " | " << interval(m[j].mu_star_ci)
         << " | " << f3(m[j].sigma) << " | " << m[j].effects << " |\n";
      std::printf("  %-22s %8.3f %8.3f [%s] %8.3f\n", names[j].c_str(), m[j].mu, m[j].mu_star,
                  interval(m[j].mu_star_ci).c_str(), m[j].sigma);
      ms.value.push_back(m[j].mu_star), ms.lo.push_back(m[j].mu_star_ci.lo), ms.hi.push_back(m[j].mu_star_ci.hi);
      ss.value.push_back(m[j].sigma);
    }
    bc.series = {ms, ss};
    io::write_bar_png(out + "/morris.png", bc);
  }

  io::BarChart sc;
  sc.title = "Sobol indices of the AoR";
  sc.ylabel = "share of the AoR variance";
  sc.categories = names;
  if (z.sobol) {
    const std::vector<double> ys(y.begin() + static_cast<long>(z.morris ? morris.unit.size() : 0), y.end());
    const auto s = calib::sobol_indices(saltelli, ys, B, conf, z.design_seed + 2);
    std::ofstream f(out + "/sobol.csv");
    f << "parameter,first_order,first_ci_lo,first_ci_hi,total,total_ci_lo,total_ci_hi\n";
    md << "\n## Sobol indices (Saltelli sampling)\n\nN = " << z.samples << ", " << saltelli.unit.size() << " runs; "
       << s.rows_used << " of " << z.samples << " rows complete. Mean AoR " << f3(s.mean) << " deg, variance "
       << f3(s.variance) << " deg^2. First order: Saltelli (2010); total: Jansen (1999); " << ci
       << " percentile bootstrap over the rows (" << B << " resamples).\n\n"
       << "| parameter | S1 | S1 " << ci << " | ST | ST " << ci << " |\n|---|---|---|---|---|\n";
    std::printf("\nSobol (%zu runs, %zu complete rows): parameter, S1 [interval], ST [interval]\n", saltelli.unit.size(),
                s.rows_used);
    io::BarSeries s1{"S1 (Saltelli, " + ci + ")", {}, {}, {}}, st{"ST (Jansen, " + ci + ")", {}, {}, {}};
    for (std::size_t j = 0; j < k; ++j) {
      const auto& q = s.indices[j];
      f << names[j] << "," << q.first << "," << q.first_ci.lo << "," << q.first_ci.hi << "," << q.total << ","
        << q.total_ci.lo << "," << q.total_ci.hi << "\n";
      md << "| " << names[j] << " | " << f3(q.first) << " | " << interval(q.first_ci) << " | " << f3(q.total) << " | "
         << interval(q.total_ci) << " |\n";
      std::printf("  %-22s %7.3f [%s] %7.3f [%s]\n", names[j].c_str(), q.first, interval(q.first_ci).c_str(), q.total,
                  interval(q.total_ci).c_str());
      s1.value.push_back(q.first), s1.lo.push_back(q.first_ci.lo), s1.hi.push_back(q.first_ci.hi);
      st.value.push_back(q.total), st.lo.push_back(q.total_ci.lo), st.hi.push_back(q.total_ci.hi);
    }
    sc.series = {s1, st};
  }

  if (z.surrogate) {
    try {
      const calib::QuadraticSurface q = calib::fit_quadratic(unit, y);
      const calib::SobolResult qs = calib::sobol_of_function(k, 1 << 14, q);
      std::ofstream f(out + "/surrogate.csv");
      f << "term,coefficient\n";
      std::vector<std::string> terms{"1"};
      for (const auto& n : names) terms.push_back("u_" + n);
      for (std::size_t i = 0; i < k; ++i)
        for (std::size_t j = i; j < k; ++j) terms.push_back("u_" + names[i] + "*u_" + names[j]);
      for (std::size_t t = 0; t < terms.size(); ++t) f << terms[t] << "," << q.coef[t] << "\n";
      md << "\n## Quadratic response surface\n\nFitted to all " << q.points << " successful points on the unit cube (u = 0 at lo, 1 at hi"
         << (std::any_of(z.parameters.begin(), z.parameters.end(), [](const auto& p) { return p.log; }) ? "; log-scaled parameters geometrically" : "")
         << "): " << terms.size() << " coefficients (surrogate.csv). Fit RMSE " << f3(q.fit_rmse)
         << " deg; leave-one-out RMSE " << f3(q.loo_rmse) << " deg; Q^2 = " << f3(q.q2)
         << ". Sobol indices of the surface (Saltelli, N = 16384 on the surface, no simulations):\n\n"
         << "| parameter | S1 (surface) | ST (surface) |\n|---|---|---|\n";
      std::printf("\nquadratic surface over %zu points: fit RMSE %.3f deg, leave-one-out RMSE %.3f deg, Q^2 %.3f\n",
                  q.points, q.fit_rmse, q.loo_rmse, q.q2);
      io::BarSeries a{"S1 (quadratic surface)", {}, {}, {}}, b{"ST (quadratic surface)", {}, {}, {}};
      for (std::size_t j = 0; j < k; ++j) {
        md << "| " << names[j] << " | " << f3(qs.indices[j].first) << " | " << f3(qs.indices[j].total) << " |\n";
        std::printf("  %-22s S1 %.3f  ST %.3f (surface)\n", names[j].c_str(), qs.indices[j].first, qs.indices[j].total);
        a.value.push_back(qs.indices[j].first), b.value.push_back(qs.indices[j].total);
      }
      sc.series.push_back(a), sc.series.push_back(b);
      f << "loo_rmse_deg," << q.loo_rmse << "\nq2," << q.q2 << "\nfit_rmse_deg," << q.fit_rmse << "\n";
    } catch (const InputError& e) {
      md << "\n## Quadratic response surface\n\nNot fitted: " << e.what() << "\n";
      std::printf("\nquadratic surface not fitted: %s\n", e.what());
    }
  }
  if (!sc.series.empty()) io::write_bar_png(out + "/sobol.png", sc);
  {
    std::ofstream f(out + "/sensitivity.md");
    f << md.str();
  }
  std::printf("\nwrote %s/sensitivity.md, points.csv%s%s%s; %d new evaluations in %s\n", out.c_str(),
              z.morris ? ", morris.csv/png" : "", z.sobol ? ", sobol.csv" : "",
              sc.series.empty() ? "" : ", sobol.png", run.new_count, hms(run.seconds).c_str());
  return 0;
}

}  // namespace demcal::app
