// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/size_bridge_run.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "calib/size_bridge.hpp"
#include "core/stats.hpp"
#include "engine/aor_values.hpp"
#include "engine/batch_study.hpp"
#include "engine/report.hpp"
#include "io/evaluation_log.hpp"
#include "io/plot.hpp"
#include "io/toml_reader.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

// an evaluation's per-seed angles by one estimator (the logged measurement; the study's own from
// its values where a log of an older demcal kept only those)
std::vector<double> angles(const calib::Evaluation& e, const std::string& est, const std::string& chosen) {
  if (const std::vector<double>* v = aor_seed_values(e, "aor_" + est + "_deg")) return *v;
  return est == chosen ? e.values : std::vector<double>{};
}

struct SizeRuns {  // every successful run of the bridge, by diameter (in the order first run)
  std::vector<double> sizes;
  std::map<double, std::vector<calib::Evaluation>> at;
  double wall = 0.0;   // the bridge's runs' wall times, summed (failed ones too)
  double steps = 0.0;  // and their particle-steps (the budget: deterministic, unlike wall times)
  std::vector<calib::SeedPoints> points(double d_mean, const std::string& est, const std::string& chosen) const {
    std::vector<calib::SeedPoints> out;
    for (double D : sizes) {
      calib::SeedPoints p{d_mean / D, {}};
      for (const auto& e : at.at(D)) {
        const std::vector<double> y = angles(e, est, chosen);
        p.y.insert(p.y.end(), y.begin(), y.end());
      }
      out.push_back(p);
    }
    return out;
  }
  std::vector<std::uint64_t> seeds(double D) const {
    std::vector<std::uint64_t> s;
    if (const auto it = at.find(D); it != at.end())
      for (const auto& e : it->second) s.insert(s.end(), e.seeds.begin(), e.seeds.end());
    return s;
  }
  // particle-steps per seed at D (the runs there), NaN where none ran
  double cost_per_seed(double D) const {
    double w = 0, n = 0;
    if (const auto it = at.find(D); it != at.end())
      for (const auto& e : it->second) w += particle_steps(e), n += e.seeds.size();
    return n > 0 && w > 0 ? w / n : NAN;
  }
};

// The next batch: the size where `batch` more seeds narrow the simulations' half-width most per
// particle-step; 0 where no size fits the budget left or none narrows it.
double next_size(const SizeRuns& runs, const std::vector<double>& options, const std::vector<calib::SeedPoints>& at,
                 const calib::RootFit& fit, double d_mean, double x_fit, double x_lab, double half, int batch,
                 double steps_left, std::string& why) {
  double largest = 0;
  for (double D : runs.sizes)
    if (std::isfinite(runs.cost_per_seed(D))) largest = std::max(largest, D);
  double best = 0, best_rate = 0;
  for (double D : options) {
    double cost = runs.cost_per_seed(D);
    if (!std::isfinite(cost)) cost = runs.cost_per_seed(largest) * std::pow(D / largest, 4);
    cost *= batch;
    const double planned = calib::planned_sim_half(at, fit, x_fit, x_lab, d_mean / D, batch);
    const double rate = (half * half - planned * planned) / cost;
    if (!(cost <= steps_left) || !(rate > best_rate)) continue;
    best = D, best_rate = rate;
  }
  if (best == 0) why = "no size's next batch fits the budget left or narrows the interval";
  return best;
}

void write_bridge_picture(const std::string& path, const std::string& name, double value,
                          const std::vector<calib::SeedPoints>& at, const calib::SeedLine& line, double x_lab,
                          double aor_lab, double band_lab, double lab_diameter, double D0, double target) {
  io::LinePlot pic;
  char v[32];
  std::snprintf(v, sizeof v, "%.4f", value);
  pic.title = "size bridge: AoR at " + name + " = " + v + " against d_mean / D";
  pic.xlabel = "d_mean / D";
  pic.ylabel = "AoR (deg)";
  pic.x_min = 0.0;
  io::PlotSeries seeds{"each seed", {}, {}, {}, false, true}, means{"mean +- s.e.", {}, {}, {}, false, true};
  for (const auto& q : at) {
    for (double y : q.y) seeds.x.push_back(q.x), seeds.y.push_back(y);
    const SampleStats m = sample_stats(q.y);
    means.x.push_back(q.x), means.y.push_back(m.mean), means.yerr.push_back(m.standard_error);
  }
  io::PlotSeries fitted{"fit A + B x, 95 % band", {}, {}, {}, true, false}, lo{"", {}, {}, {}, true, false},
      hi{"", {}, {}, {}, true, false};
  lo.dashed = hi.dashed = true;
  lo.colour = hi.colour = 2;  // the band's edges in the fit's colour (its position in the series)
  const double t = line.t(0.95);
  double xmax = 0;
  for (const auto& q : at) xmax = std::max(xmax, q.x);
  for (int i = 0; i <= 40; ++i) {
    const double x = xmax * 1.05 * i / 40.0;
    const double y = line.at(x), w = t * line.sd_at(x);
    fitted.x.push_back(x), fitted.y.push_back(y), lo.x.push_back(x), lo.y.push_back(y - w), hi.x.push_back(x),
        hi.y.push_back(y + w);
  }
  io::PlotSeries lab{
      "lab D = " + io::num(lab_diameter * 1e3) + " mm (extrapolated)", {x_lab}, {aor_lab}, {band_lab}, false, true};
  pic.series = {seeds, means, fitted, lo, hi, lab};
  pic.hlines = {{target, "target at D = " + io::num(D0 * 1e3) + " mm", 0.0}};
  io::write_png(path, pic);
}

// One bridge run: logged (or read back), printed, kept in `runs` when it did not fail.
void bridge_run(io::Hdf5EvaluationLog& log, std::size_t k, double D, const std::vector<std::uint64_t>& seeds,
                const BridgeRequest& q, const SeedsRun& run, SizeRuns& runs) {
  calib::Evaluation e;
  const bool replayed = k < log.evaluations().size();
  if (replayed) {
    e = log.evaluations()[k];
  } else {
    experiments::LiftingCylinderSpec s = q.spec;
    s.fill_height = q.spec.fill_height / q.spec.diameter * D, s.diameter = D;
    e = run(s, seeds, "size_bridge_D" + io::num(D * 1e3) + "mm_" + std::to_string(k + 1));
    e.x = {D};
    log.append(e);
  }
  runs.wall += e.wall_seconds, runs.steps += particle_steps(e);
  const SampleStats m = sample_stats(e.values);
  report::printf("  D = %.0f mm%s: ", D * 1e3, replayed ? " (from log)" : "");
  if (e.failed) {
    report::printf("FAILED: %s\n", e.message.c_str());
    return;
  }
  std::string list;
  for (auto s : e.seeds) list += (list.empty() ? "" : ",") + std::to_string(s);
  report::printf("AoR %.2f +- %.2f deg over %zu seeds (seeds %s), %s\n", m.mean, m.standard_error, e.values.size(),
                 list.c_str(), hms(e.wall_seconds).c_str());
  if (!runs.at.count(D)) runs.sizes.push_back(D);
  runs.at[D].push_back(e);
}

void write_numbers(std::ostringstream& result, const std::string& key, const std::vector<double>& v) {
  result << key << " = [";
  for (std::size_t k = 0; k < v.size(); ++k) result << (k ? ", " : "") << v[k];
  result << "]\n";
}

// The lab's cylinder at the bridged value, its angle against the target (every estimator's per seed).
void verify_at_lab_size(const BridgeRequest& q, const SeedsRun& run, double value, std::ostringstream& result) {
  const StudyConfig& c = *q.c;
  const SizeBridgeSettings& b = c.size_bridge;
  // the bridge's first seeds, continued where it has fewer
  std::vector<std::uint64_t> seeds(b.seeds.begin(),
                                   b.seeds.begin() + std::min<std::size_t>(b.seeds.size(), b.verify_seeds));
  if (seeds.size() < static_cast<std::size_t>(b.verify_seeds)) {
    const std::vector<std::uint64_t> more = more_seeds(c, seeds, b.verify_seeds - seeds.size());
    seeds.insert(seeds.end(), more.begin(), more.end());
  }
  const std::string path = q.out + "/lab_size.log.h5";
  io::Hdf5EvaluationLog log(path, {"diameter", q.parameter.name}, c.text, q.resume && fs::exists(path));
  calib::Evaluation e;
  const bool replayed = !log.evaluations().empty();
  report::printf("\nat the lab's size: D = %.0f mm at %s = %.4f (the bridged value), %zu seeds\n", b.lab_diameter * 1e3,
                 q.parameter.name.c_str(), value, seeds.size());
  if (replayed) {
    e = log.evaluations().front();
  } else {
    experiments::LiftingCylinderSpec s = q.spec;
    s.fill_height = q.spec.fill_height / q.spec.diameter * b.lab_diameter, s.diameter = b.lab_diameter;
    experiments::lifting_cylinder_fields().assign_candidate(s, q.parameter.name, value);
    e = run(s, seeds, "lab_size");
    e.x = {b.lab_diameter, value};
    log.append(e);
  }
  result << "\n[lab_size]\ndiameter = " << b.lab_diameter << "\n"
         << q.parameter.name << " = " << e.x[1] << "\nseeds = " << e.seeds.size() << "\nwall_s = " << e.wall_seconds
         << "\n";
  if (e.failed) {
    report::printf("  FAILED: %s\n", e.message.c_str());
    result << "failed = \"" << e.message << "\"\n";
    return;
  }
  const SampleStats m = sample_stats(e.values);
  const double t = e.values.size() > 1 ? gsl_cdf_tdist_Pinv(0.975, e.values.size() - 1.0) : INFINITY;
  const double lo = m.mean - t * m.standard_error, hi = m.mean + t * m.standard_error;
  const bool holds = lo <= q.target && q.target <= hi;
  report::printf("  %sAoR %.2f +- %.2f deg (95 %% [%.2f, %.2f], %zu seeds) against the target %.2f: %s; %s\n",
                 replayed ? "(from log) " : "", m.mean, m.standard_error, lo, hi, e.values.size(), q.target,
                 holds ? "the interval holds it" : "the interval misses it", hms(e.wall_seconds).c_str());
  result << "aor = " << m.mean << "\naor_standard_error = " << m.standard_error << "\naor_ci95 = [" << lo << ", " << hi
         << "]\ntarget_aor = " << q.target << "\ntarget_within_ci95 = " << (holds ? "true" : "false") << "\n";
  write_numbers(result, "seed_list", std::vector<double>(e.seeds.begin(), e.seeds.end()));
  for (const char* est : kAorEstimators) {
    const std::vector<double> y = angles(e, est, c.estimator);
    if (y.empty()) continue;
    write_numbers(result, std::string("aor_") + est + "_per_seed", y);
    report::printf("  %s per seed:", est);
    for (double v : y) report::printf(" %.2f", v);
    report::printf(" deg\n");
  }
}

}  // namespace

namespace {

struct BridgeRuns {  // what a bridge has run, and where the next run goes in its log
  io::Hdf5EvaluationLog& log;
  SizeRuns& runs;
  std::size_t& k;
};
struct BridgeGeometry {
  double d_mean, x_fit, x_lab;
};

// More seeds, a batch at a time, until the simulations' part is within the target or the budget is
// spent (`stop` says which; `f` is the last fit).
void add_seeds(const BridgeRequest& q, const SeedsRun& run, BridgeRuns r, BridgeGeometry g, calib::BridgeFit& f,
               std::string& stop, bool& reached) {
  const StudyConfig& c = *q.c;
  const SizeBridgeSettings& b = c.size_bridge;
  const calib::Parameter& p = q.parameter;
  const calib::RootFit& fit = q.fits.at(c.estimator);
  const double d_mean = g.d_mean, x_fit = g.x_fit, x_lab = g.x_lab;
  SizeRuns& runs = r.runs;
  std::vector<double> options = runs.sizes;
  for (double D : b.more_diameters)
    if (std::find(options.begin(), options.end(), D) == options.end()) options.push_back(D);
  for (;;) {
    if (f.ok && f.sim_half <= b.target_half_width) {
      stop = "the simulations' part is within the target", reached = true;
      break;
    }
    if (!f.ok) {
      stop = f.note;
      break;
    }
    const double left = b.max_particle_steps - runs.steps;
    const double D = next_size(runs, options, runs.points(d_mean, c.estimator, c.estimator), fit, d_mean, x_fit, x_lab,
                               f.sim_half, static_cast<int>(b.seeds.size()), left, stop);
    if (D == 0) {
      stop = "the budget is spent: " + stop;
      break;
    }
    report::printf("  half-width %.4f > %g: %zu more seeds at D = %.0f mm\n", f.sim_half, b.target_half_width,
                   b.seeds.size(), D * 1e3);
    bridge_run(r.log, r.k++, D, more_seeds(c, runs.seeds(D), b.seeds.size()), q, run, runs);
    f = calib::bridge_fit(runs.points(d_mean, c.estimator, c.estimator), fit, q.value, x_fit, x_lab, p.lo, p.hi);
  }
}

// The bridge's lines, its keys in result (every estimator's), its picture, then the lab's size.
void write_bridge(const BridgeRequest& q, const calib::BridgeFit& f, const SizeRuns& runs, const std::string& stop,
                  bool reached, BridgeGeometry g, const SeedsRun& run, std::ostringstream& result) {
  const StudyConfig& c = *q.c;
  const SizeBridgeSettings& b = c.size_bridge;
  const calib::Parameter& p = q.parameter;
  const double d_mean = g.d_mean, x_fit = g.x_fit, x_lab = g.x_lab, D0 = q.spec.diameter;
  result
      << "\n[size_bridge]\nmodel = \"AoR = A + B d_mean / D, OLS over every seed; p_lab = p_fit - B (x_lab - x_fit) / "
         "(dAoR/dp)\"\nlab_diameter = "
      << b.lab_diameter << "\nd_mean = " << d_mean << "\n";
  if (!f.ok) {
    report::printf("  size bridge: %s\n", f.note.c_str());
    result << "note = \"" << f.note << "\"\n";
    return;
  }
  const calib::SeedLine& line = f.line;
  report::printf("  AoR = %.2f %+.2f d_mean/D (OLS over %d seed angles at %zu sizes, residual sd %.2f deg)\n", line.a,
                 line.b, line.n, runs.sizes.size(), std::sqrt(line.s2));
  report::printf(
      "  at the lab's D = %.0f mm the fitted value gives AoR %.2f deg (95 %% [%.2f, %.2f]); the size shifts "
      "the angle by %+.2f +- %.2f deg\n",
      b.lab_diameter * 1e3, f.aor_lab, f.aor_lab - f.band_lab, f.aor_lab + f.band_lab, f.delta, f.se_delta);
  report::printf(
      "  %s for the lab's size: %.4f; the simulations' part of its 95 %% interval +-%.4f [%.4f, %.4f]%s, "
      "the lab pile's own +-%.4f, in all [%.4f, %.4f]%s (fitted at D = %.0f mm: %.4f); %s of runs\n",
      p.name.c_str(), f.value_lab, f.sim_half, f.sim_lo, f.sim_hi,
      b.target_half_width > 0
          ? (" (target <= " + io::num(b.target_half_width) + (reached ? ": reached)" : ": not reached)")).c_str()
          : "",
      1.959964 * f.se_pile, f.lo, f.hi, f.identified ? "" : " (reaches the search range: not identified)", D0 * 1e3,
      q.value, hms(runs.wall).c_str());
  report::printf("  stopped: %s\n", stop.c_str());
  std::vector<double> diam, mean, se, n;
  for (double D : runs.sizes) {
    std::vector<double> y;
    for (const auto& e : runs.at.at(D)) y.insert(y.end(), e.values.begin(), e.values.end());
    const SampleStats m = sample_stats(y);
    diam.push_back(D), mean.push_back(m.mean), se.push_back(m.standard_error), n.push_back(y.size());
  }
  write_numbers(result, "diameters", diam);
  write_numbers(result, "seeds_per_size", n);
  write_numbers(result, "aor_mean", mean);
  write_numbers(result, "aor_standard_error", se);
  result << "intercept = " << line.a << "\nslope_per_d_over_D = " << line.b << "\nresidual_sd = " << std::sqrt(line.s2)
         << "\naor_at_lab = " << f.aor_lab << "\naor_at_lab_ci95 = [" << f.aor_lab - f.band_lab << ", "
         << f.aor_lab + f.band_lab << "]\nsize_shift_deg = " << f.delta
         << "\nsize_shift_standard_error = " << f.se_delta << "\n"
         << p.name << "_lab = " << f.value_lab << "\n"
         << p.name << "_lab_ci95 = [" << f.lo << ", " << f.hi << "]  # the simulations' part and the lab pile's\n"
         << p.name << "_lab_simulation_ci95 = [" << f.sim_lo << ", " << f.sim_hi << "]\n"
         << p.name << "_lab_simulation_half_width = " << f.sim_half << "\n"
         << p.name << "_lab_pile_half_width = " << 1.959964 * f.se_pile << "\n"
         << p.name << "_lab_identified = " << (f.identified ? "true" : "false")
         << "\ntarget_half_width = " << b.target_half_width << "\ntarget_reached = " << (reached ? "true" : "false")
         << "\nstop = \"" << stop << "\"\nwall_s = " << runs.wall << "\nparticle_steps = " << runs.steps << "\n";
  // every estimator (its own root fit at the fit's size, its angles of the same runs)
  for (const char* est : kAorEstimators) {
    if (est == c.estimator || !q.fits.count(est)) continue;
    const calib::BridgeFit g = calib::bridge_fit(runs.points(d_mean, est, c.estimator), q.fits.at(est),
                                                 q.fits.at(est).root, x_fit, x_lab, p.lo, p.hi);
    if (!g.ok) continue;
    report::printf("  the %s estimator: %s for the lab's size %.4f, simulations +-%.4f, in all [%.4f, %.4f]\n", est,
                   p.name.c_str(), g.value_lab, g.sim_half, g.lo, g.hi);
    result << p.name << "_lab_" << est << " = " << g.value_lab << "\n"
           << p.name << "_lab_" << est << "_ci95 = [" << g.lo << ", " << g.hi << "]\n"
           << p.name << "_lab_" << est << "_simulation_ci95 = [" << g.sim_lo << ", " << g.sim_hi << "]\n";
  }
  write_bridge_picture(q.out + "/size_bridge.png", p.name, q.value, runs.points(d_mean, c.estimator, c.estimator), line,
                       x_lab, f.aor_lab, f.band_lab, b.lab_diameter, D0, q.target);
  if (b.verify_at_lab_size) verify_at_lab_size(q, run, f.value_lab, result);
}

}  // namespace

void size_bridge(const BridgeRequest& q, const SeedsRun& run, std::ostringstream& result) {
  const StudyConfig& c = *q.c;
  const SizeBridgeSettings& b = c.size_bridge;
  const calib::Parameter& p = q.parameter;
  const double d_mean = 0.5 * (q.spec.d_min + q.spec.d_max) * q.spec.scale, D0 = q.spec.diameter;
  const double x_fit = d_mean / D0, x_lab = d_mean / b.lab_diameter;
  std::string listed;
  for (double d : b.diameters) listed += (listed.empty() ? "" : ", ") + io::num(d * 1e3);
  report::printf(
      "\nsize bridge: %s = %.4f at D = %s mm and the fit's %.0f mm (H / D = %.2f), %zu seeds each; lab D = %.0f mm\n",
      p.name.c_str(), q.value, listed.c_str(), D0 * 1e3, q.spec.fill_height / q.spec.diameter, b.seeds.size(),
      b.lab_diameter * 1e3);
  if (b.target_half_width > 0)
    report::printf(
        "  then more seeds, %zu at a time, where they narrow the simulations' part of the interval most per "
        "particle-step, "
        "until its half-width is within %g or the runs have taken %.3g particle-steps\n",
        b.seeds.size(), b.target_half_width, b.max_particle_steps);
  const calib::RootFit& fit = q.fits.at(c.estimator);
  io::Hdf5EvaluationLog log(q.out + "/size_bridge.log.h5", {"diameter"}, c.text, q.resume);
  SizeRuns runs;
  std::size_t k = 0;
  // the fit's own size first (at the fitted value with the bridge's seeds), then each larger one
  std::vector<double> first = b.diameters;
  first.insert(first.begin(), D0);
  for (double D : first) bridge_run(log, k++, D, b.seeds, q, run, runs);
  std::string stop = "the sizes ran once (no target_half_width)";
  bool reached = false;
  calib::BridgeFit f =
      calib::bridge_fit(runs.points(d_mean, c.estimator, c.estimator), fit, q.value, x_fit, x_lab, p.lo, p.hi);
  if (b.target_half_width > 0) add_seeds(q, run, {log, runs, k}, {d_mean, x_fit, x_lab}, f, stop, reached);
  write_bridge(q, f, runs, stop, reached, {d_mean, x_fit, x_lab}, run, result);
}

}  // namespace demcal::engine
