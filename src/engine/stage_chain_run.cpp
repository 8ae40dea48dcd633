// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/stage_chain_run.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/error.hpp"
#include "engine/report.hpp"
#include "io/evaluation_log.hpp"
#include "io/plot.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

// seed -> angle (the study's estimator) over every evaluation at x == at (one parameter), or at
// x == {p, at} for the carried runs
std::map<std::uint64_t, double> angles_by_seed(const std::vector<calib::Evaluation>& evs, double at) {
  std::map<std::uint64_t, double> m;
  for (const auto& e : evs)
    if (!e.failed && e.x.size() == 1 && e.x[0] == at)
      for (std::size_t k = 0; k < e.seeds.size() && k < e.values.size(); ++k) m[e.seeds[k]] = e.values[k];
  return m;
}

const calib::Parameter& parameter(const StudyConfig& c, const std::string& name) {
  for (const auto& p : c.parameters)
    if (p.name == name) return p;
  throw InputError(c.source + ": no [[parameter]] named '" + name + "'");
}

// The total interval into `now`, its keys into result, its lines printed.
void report_carried(const StudyConfig& c, const calib::ChainedRoot& ch, StageAnswer& now, std::ostringstream& result) {
  const calib::Parameter& p = parameter(c, now.parameter);
  now.lo = ch.lo, now.hi = ch.hi;
  now.identified = now.identified && ch.hi - ch.lo <= 0.5 * (p.hi - p.lo);
  const int pc = static_cast<int>(std::lround(100 * c.confidence));
  result << now.parameter << "_ci95 = [" << ch.lo << ", " << ch.hi
         << "]  # with the earlier stages' intervals carried\n"
         << "carried = [";
  for (std::size_t q = 0; q < ch.carried.size(); ++q) result << (q ? ", " : "") << "\"" << ch.carried[q].name << "\"";
  result << "]\ncarried_method = \"the test at both ends of each earlier interval, x held at the final point with "
            "its seeds (paired); the root moved along this stage's line; parts added in quadrature "
            "(calib/stage_chain.hpp)\"\n";
  for (const calib::Carried& q : ch.carried) {
    const std::string key = "carried_" + q.name;
    result << key << "_interval = [" << q.lo << ", " << q.hi << "]\n"
           << key << "_identified = " << (q.identified ? "true" : "false") << "\n"
           << key << "_shift = [" << q.shift_lo << ", " << q.shift_hi << "]\n"
           << key << "_shift_se = [" << q.shift_lo_se << ", " << q.shift_hi_se << "]\n"
           << key << "_part = [" << -q.down << ", " << q.up << "]\n"
           << key << "_dAoR_deg_per_unit = " << q.dA_dp << "\n"
           << key << "_dAoR_se = " << q.dA_dp_se << "\n"
           << "d_" << now.parameter << "_d_" << q.name << " = " << q.dx_dp << "\n"
           << key << "_pairs = " << q.pairs << "\n";
    report::printf(
        "  carried %s%s: %s at %.4f / %.4f moves %s by %+.4f +- %.4f / %+.4f +- %.4f (%d paired seeds; d AoR / d %s = "
        "%.1f +- %.1f deg per unit over that interval): its part of the interval -%.4f / +%.4f\n",
        q.name.c_str(), q.identified ? "" : " (not identified: the range that fits)", q.name.c_str(), q.lo, q.hi,
        now.parameter.c_str(), q.shift_lo, q.shift_lo_se, q.shift_hi, q.shift_hi_se, q.pairs, q.name.c_str(), q.dA_dp,
        q.dA_dp_se, q.down, q.up);
  }
  report::printf("  %s = %.4f, %d %% interval [%.4f, %.4f] with the earlier stages carried (its own [%.4f, %.4f])\n",
                 now.parameter.c_str(), now.value, pc, ch.lo, ch.hi, ch.own_lo, ch.own_hi);
}

}  // namespace

bool carry_earlier_stages(const StudyConfig& c, const std::vector<StageAnswer>& earlier, const StudyStage& stage,
                          StageAnswer& now, const experiments::LiftingCylinderSpec& spec, const std::string& out,
                          bool resume, const SeedsRun& run, std::ostringstream& result) {
  // the last earlier answer of each parameter the stage neither fits nor holds
  std::vector<const StageAnswer*> from;
  for (auto it = earlier.rbegin(); it != earlier.rend(); ++it)
    if (it->parameter != now.parameter && !stage.set.count(it->parameter) &&
        std::none_of(from.begin(), from.end(), [&](const StageAnswer* a) { return a->parameter == it->parameter; }))
      from.push_back(&*it);
  if (from.empty()) return false;
  const std::map<std::uint64_t, double> ref = angles_by_seed(now.evaluations, now.x_ref);
  std::vector<std::uint64_t> seeds;
  for (const auto& [s, v] : ref) seeds.push_back(s);
  report::printf("  carried into %s: the test at %s = %.4f (the final point, its %zu seeds) at both ends of",
                 now.parameter.c_str(), now.parameter.c_str(), now.x_ref, seeds.size());
  for (const auto* a : from) report::printf(" %s's interval [%.4f, %.4f]", a->parameter.c_str(), a->lo, a->hi);
  report::printf("\n");

  const std::string path = out + "/" + stage.name + "_carry.log.h5";
  io::Hdf5EvaluationLog log(path, {"carried_value", now.parameter}, c.text, resume && fs::exists(path));
  std::vector<calib::CarryEnds> ends;
  int k = 0;
  for (const auto* a : from) {
    calib::CarryEnds e;
    e.name = a->parameter, e.value = a->value, e.lo = a->lo, e.hi = a->hi, e.identified = a->identified;
    for (const auto& [s, v] : ref) e.ref.push_back(v);
    for (double end : {a->lo, a->hi}) {
      std::vector<double>& at = end == a->lo ? e.at_lo : e.at_hi;
      if (end == a->value) {  // the interval ends at the answer (a bound of the range): no shift there
        at = e.ref;
        continue;
      }
      calib::Evaluation ev;
      const bool replayed = static_cast<std::size_t>(k) < log.evaluations().size();
      if (replayed) {
        ev = log.evaluations()[k];
      } else {
        experiments::LiftingCylinderSpec s = spec;
        experiments::lifting_cylinder_fields().assign_candidate(s, a->parameter, end);
        experiments::lifting_cylinder_fields().assign_candidate(s, now.parameter, now.x_ref);
        ev = run(s, seeds, stage.name + "_carry" + std::to_string(k + 1));
        ev.x = {end, now.x_ref};
        log.append(ev);
      }
      ++k;
      now.carried_runs.push_back(ev);
      if (ev.failed) {
        report::printf("  carried: the run at %s = %.4f FAILED (%s): %s keeps its own interval\n", a->parameter.c_str(),
                       end, ev.message.c_str(), now.parameter.c_str());
        result << "carried_failed = \"" << a->parameter << " = " << end << ": " << ev.message << "\"\n";
        return false;
      }
      std::map<std::uint64_t, double> by_seed;
      for (std::size_t q = 0; q < ev.seeds.size() && q < ev.values.size(); ++q) by_seed[ev.seeds[q]] = ev.values[q];
      for (const auto& [s, v] : ref) at.push_back(by_seed.count(s) ? by_seed[s] : NAN);
      double mean = 0;
      for (double v : at) mean += v / at.size();
      report::printf("    %s = %.4f, %s = %.4f%s: AoR %.2f deg (mean of %zu seeds)\n", a->parameter.c_str(), end,
                     now.parameter.c_str(), now.x_ref, replayed ? " (from log)" : "", mean, at.size());
    }
    ends.push_back(e);
    now.carried.push_back(a->parameter);
  }
  const calib::Parameter& p = parameter(c, now.parameter);
  const calib::ChainedRoot ch =
      calib::chain_root(now.value, now.fit.lo, now.fit.hi, now.fit.slope, std::sqrt(std::max(0.0, now.fit.var_slope)),
                        ends, c.confidence, p.lo, p.hi);
  if (!ch.ok) {
    report::printf("  carried: not combined (%s): %s keeps its own interval\n", ch.note.c_str(), now.parameter.c_str());
    result << "carried_failed = \"" << ch.note << "\"\n";
    return false;
  }
  report_carried(c, ch, now, result);
  return true;
}

namespace {

// joint_region.png: the region as the grid points inside it, its outline where closed, the stages'
// intervals, the runs of the second angle and the joint answer.
void write_region_picture(const std::string& path, const calib::JointRegion& r, const StageAnswer& first,
                          const StageAnswer& second, const std::vector<calib::PlanePoint>& b_pts,
                          const std::string& name1, const std::string& name2, int pc) {
  io::LinePlot plot;
  plot.title = "joint " + std::to_string(pc) + " % region of both angles";
  plot.xlabel = name1;
  plot.ylabel = name2;
  // the region as the grid points inside it (whatever its shape), and its outline where it is closed
  io::PlotSeries inside{"inside the joint region (a 60 x 60 grid)", {}, {}, {}, false, true};
  for (const auto& [x, y] : r.inside) inside.x.push_back(x), inside.y.push_back(y);
  inside.colour = 0;
  io::PlotSeries region{"its outline", {}, {}, {}, true, false};
  if (r.closed)
    for (const auto& [x, y] : r.boundary) region.x.push_back(x), region.y.push_back(y);
  io::PlotSeries s1{"stage " + first.stage + ": " + name1 + " interval",
                    {first.lo, first.hi},
                    {second.value, second.value},
                    {},
                    true,
                    false};
  io::PlotSeries s2{"stage " + second.stage + ": " + name2 + " interval (carried)",
                    {first.value, first.value},
                    {second.lo, second.hi},
                    {},
                    true,
                    false};
  s2.dashed = true;
  io::PlotSeries runs{"runs of the second angle", {}, {}, {}, false, true};
  std::set<std::pair<double, double>> at;  // one marker per evaluated point, not per seed
  for (const auto& q : b_pts) at.emplace(q.p1, q.p2);
  for (const auto& [x, y] : at) runs.x.push_back(x), runs.y.push_back(y);
  io::PlotSeries joint{"joint answer", {r.p1}, {r.p2}, {}, false, true};
  plot.series = {inside, s1, s2, runs, joint};
  if (r.closed) plot.series.push_back(region);
  if (!r.closed) plot.title += " (it reaches the search range)";
  io::write_png(path, plot);
}

}  // namespace

void joint_fit(const StudyConfig& c, const StageAnswer& first, const StageAnswer& second, const std::string& out,
               std::ostringstream& result) {
  const calib::Parameter &p1 = parameter(c, first.parameter), &p2 = parameter(c, second.parameter);
  // the first stage's angle: its evaluations in its line's window, at what it held of the second parameter
  const double held = first.set.count(second.parameter) ? first.set.at(second.parameter) : NAN;
  std::vector<calib::PlanePoint> a_pts, b_pts;
  for (const auto& e : first.evaluations)
    if (!e.failed && e.x.size() == 1 && e.x[0] >= first.fit.x_lo && e.x[0] <= first.fit.x_hi)
      for (double y : e.values) a_pts.push_back({e.x[0], std::isfinite(held) ? held : 0.0, y});
  for (const auto& e : second.evaluations)
    if (!e.failed && e.x.size() == 1 && e.x[0] >= second.fit.x_lo && e.x[0] <= second.fit.x_hi)
      for (double y : e.values) b_pts.push_back({first.value, e.x[0], y});
  for (const auto& e : second.carried_runs)
    if (!e.failed && e.x.size() == 2)
      for (double y : e.values) b_pts.push_back({e.x[0], e.x[1], y});
  const calib::AngleModel a = calib::fit_angle_model(a_pts, first.target, first.fit.target_sd);
  const calib::AngleModel b = calib::fit_angle_model(b_pts, second.target, second.fit.target_sd);
  const calib::JointRegion r = calib::joint_region(a, b, c.confidence, p1.lo, p1.hi, p2.lo, p2.hi);
  const int pc = static_cast<int>(std::lround(100 * c.confidence));
  report::printf("\njoint fit of both angles at once (stage %s's and stage %s's, from the same runs):\n",
                 first.stage.c_str(), second.stage.c_str());
  result << "\n[joint]\nstages = [\"" << first.stage << "\", \"" << second.stage << "\"]\n";
  if (!r.ok) {
    report::printf("  not fitted: %s\n", r.note.c_str());
    result << "note = \"not fitted: " << r.note << "\"\n";
    return;
  }
  report::printf("  AoR(%s) = %.2f %+.2f %s; AoR(%s) = %.2f %+.2f %s %+.2f %s (seed-level least squares)\n",
                 first.stage.c_str(), a.c[0], a.c[1], p1.name.c_str(), second.stage.c_str(), b.c[0], b.c[1],
                 p1.name.c_str(), b.c[2], p2.name.c_str());
  report::printf(
      "  %s = %.4f, %s = %.4f; the %d %% joint region (Q <= %.2f) spans %s in [%.4f, %.4f] and %s in "
      "[%.4f, %.4f]%s\n",
      p1.name.c_str(), r.p1, p2.name.c_str(), r.p2, pc, r.threshold, p1.name.c_str(), r.p1_lo, r.p1_hi, p2.name.c_str(),
      r.p2_lo, r.p2_hi,
      r.closed ? "" : " (the region reaches the search range's edge: a parameter is not fixed by the data)");
  result << p1.name << " = " << r.p1 << "\n"
         << p2.name << " = " << r.p2 << "\n"
         << p1.name << "_ci95 = [" << r.p1_lo << ", " << r.p1_hi << "]  # the region's extent (simultaneous)\n"
         << p2.name << "_ci95 = [" << r.p2_lo << ", " << r.p2_hi << "]\n"
         << "region_closed = " << (r.closed ? "true" : "false") << "\nthreshold = " << r.threshold << "\nmodel_"
         << first.stage << " = [" << a.c[0] << ", " << a.c[1] << ", " << a.c[2] << "]\nmodel_" << second.stage << " = ["
         << b.c[0] << ", " << b.c[1] << ", " << b.c[2] << "]\n"
         << "method = \"each angle a least-squares plane in the parameters through its seed points; region: sum of "
            "squared misfits over (prediction variance + target variance) <= 2 F(2, nu) (calib/stage_chain.hpp)\"\n"
         << "picture = \"joint_region.png\"\n";

  write_region_picture(out + "/joint_region.png", r, first, second, b_pts, p1.name, p2.name, pc);
}

}  // namespace demcal::engine
