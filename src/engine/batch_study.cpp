// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/report.hpp"
#include "engine/batch_study.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/error.hpp"
#include "engine/evaluator.hpp"
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"
#include "io/checkpoint.hpp"
#include "io/csv_table.hpp"
#include "io/evaluation_log.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

std::string hms(double s) {
  char b[32];
  if (s < 0 || !std::isfinite(s)) return "?";
  const int t = static_cast<int>(std::lround(s));
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%dh%02dm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(b, sizeof b, "%dm%02ds", t / 60, t % 60);
  return b;
}

std::string values_text(const std::vector<std::string>& names, const std::vector<double>& x) {
  std::ostringstream s;
  for (std::size_t k = 0; k < names.size(); ++k) s << (k ? " " : "") << names[k] << "=" << x[k];
  return s.str();
}

calib::PointEvaluator aor_point_evaluator(const engine::StudyConfig& c, const experiments::LiftingCylinderSpec& base,
                                          const std::vector<std::string>& names, const std::string& out_dir,
                                          bool keep_piles, double status_every_s) {
  engine::SeedEvaluatorSettings es;
  es.seeds = c.seeds;
  es.threads_per_run = c.threads_per_run;
  es.parallel_runs = 1;  // the seeds of a point in turn: the points fill the cores
  if (c.reuse_packings) es.packing_dir = out_dir + "/packings";
  auto eval = std::make_shared<engine::SeedEvaluator>(es);
  const std::string measurement = "aor_" + c.estimator + "_deg";
  if (keep_piles) fs::create_directories(out_dir + "/piles");
  return [eval, base, names, out_dir, keep_piles, measurement, status_every_s](const calib::BatchPoint& p) {
    experiments::LiftingCylinderSpec s = base;
    for (std::size_t k = 0; k < names.size(); ++k) engine::set_test_field(s, names[k], p.x[k]);
    const auto t0 = std::chrono::steady_clock::now();
    auto last = t0;
    std::function<void(const engine::RunStatus&)> status;
    if (status_every_s > 0)
      status = [&](const engine::RunStatus& st) {  // serialised by the evaluator's lock
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last).count() < status_every_s) return;
        last = now;
        report::printf("    ... point %lld, seed %llu: %s, t = %.2f s simulated, %s elapsed\n",
                       static_cast<long long>(p.index + 1), static_cast<unsigned long long>(st.seed), st.stage.c_str(),
                       st.time, hms(std::chrono::duration<double>(now - t0).count()).c_str());
      };
    const auto runs = eval->evaluate(experiments::LiftingCylinderExperiment(s), status);
    calib::Evaluation e;
    const std::string failures = engine::gather_evaluation(runs, measurement, e);
    if (!failures.empty()) e.failed = true, e.message = failures;
    double sum = 0;
    for (double v : e.values) sum += v;
    e.objective = sum / static_cast<double>(e.values.size());
    if (keep_piles && !runs.front().failed) {
      const std::string pile = out_dir + "/piles/point" + std::to_string(p.index + 1) + ".h5";
      const std::string note =
          side_file("pile " + pile, [&] { io::write_checkpoint(pile, runs.front().measurements.final_state); });
      if (!note.empty()) e.notes += (e.notes.empty() ? "" : "; ") + note;
    }
    return e;
  };
}

calib::BatchSettings batch_settings(const engine::StudyConfig& c) {
  calib::BatchSettings bs;
  bs.slots = c.parallel_runs;
  bs.threads_per_evaluation = c.threads_per_run;
  return bs;
}

std::string batch_layout(const calib::BatchSettings& bs) {
  const auto& g = calib::process_group();
  const int t = bs.threads_per_evaluation;
  char b[160];
  std::snprintf(b, sizeof b, "%d process%s x %d evaluation%s at a time x %d thread%s", g.size, g.size > 1 ? "es" : "",
                calib::batch_slots(bs), calib::batch_slots(bs) > 1 ? "s" : "", t, t > 1 ? "s" : "");
  return b;
}

int LoggedBatch::exit_status() const {
  std::size_t failed = 0;
  for (const auto& e : by_index) failed += e.failed;
  if (by_index.empty() || failed < by_index.size()) return 0;
  report::eprintf("demcal: every one of the %zu evaluations failed (the first: %s)\n", by_index.size(),
                  by_index.front().message.c_str());
  return 3;
}

LoggedBatch batch_from_table(const std::vector<calib::BatchPoint>& points, const std::vector<std::string>& names,
                             const std::vector<std::uint64_t>& seeds, const std::string& table_path,
                             const std::string& value_prefix) {
  const io::CsvTable t = io::read_csv_table(table_path);
  std::vector<std::size_t> coord, value;
  for (const auto& n : names) coord.push_back(t.column(n));
  for (auto seed : seeds) value.push_back(t.column(value_prefix + std::to_string(seed)));
  const std::size_t failed = t.column("failed"), wall = t.column("wall_seconds");
  // every measurement's per-seed columns, <name>_seed<seed> (write_sweep_table), besides the values'
  std::map<std::string, std::vector<std::size_t>> measured;
  const std::string first = "_seed" + (seeds.empty() ? std::string() : std::to_string(seeds.front()));
  for (const std::string& col : t.columns) {
    if (seeds.empty() || col.size() <= first.size() || col == value_prefix + std::to_string(seeds.front()) ||
        col.compare(col.size() - first.size(), first.size(), first) != 0)
      continue;
    const std::string name = col.substr(0, col.size() - first.size());
    for (auto seed : seeds) measured[name].push_back(t.column(name + "_seed" + std::to_string(seed)));
  }
  auto same = [](double a, double b) { return std::fabs(a - b) <= 5e-6 * std::max(1.0, std::fabs(b)); };
  LoggedBatch out;
  std::vector<bool> used(t.rows.size(), false);
  for (const auto& p : points) {
    std::size_t r = 0;
    for (; r < t.rows.size(); ++r) {
      if (used[r]) continue;
      bool match = true;
      for (std::size_t k = 0; k < names.size() && match; ++k) match = same(t.rows[r][coord[k]], p.x[k]);
      if (match) break;
    }
    if (r == t.rows.size())
      throw InputError(table_path + ": no row for point " + std::to_string(p.index + 1) + " (" +
                       values_text(names, p.x) + "): the table was written for another config");
    used[r] = true;
    calib::Evaluation e;
    e.x = p.x;
    e.index = static_cast<std::int64_t>(p.index);
    e.seeds = seeds;
    for (std::size_t k : value)
      if (std::isfinite(t.rows[r][k])) e.values.push_back(t.rows[r][k]);
    e.failed = t.rows[r][failed] != 0;
    if (e.failed) e.message = "failed in the run that wrote " + table_path;
    e.wall_seconds = t.rows[r][wall];
    for (const auto& [name, cols] : measured)
      for (std::size_t k : cols) e.measurements[name].push_back(t.rows[r][k]);
    out.by_index.push_back(std::move(e));
  }
  report::printf("--redraw: %zu points read back from %s (nothing run)\n", points.size(), table_path.c_str());
  return out;
}

LoggedBatch run_logged_batch(const std::vector<calib::BatchPoint>& points, const std::vector<std::string>& names,
                             const std::string& config_text, const calib::BatchSettings& bs,
                             const std::string& log_path, bool resume, const calib::PointEvaluator& evaluate,
                             const std::function<std::string(const calib::Evaluation&)>& describe) {
  const auto& g = calib::process_group();
  LoggedBatch out;
  if (!g.is_root()) {
    calib::run_batch(points, {}, evaluate, bs, [](const calib::BatchResult&) {});
    return out;
  }
  io::Hdf5EvaluationLog log(log_path, names, config_text, resume);
  out.by_index.resize(points.size());
  std::vector<bool> have(points.size(), false);
  for (const auto& e : log.evaluations()) {  // copies: the log's vector grows below
    const std::size_t i = e.index >= 0 ? static_cast<std::size_t>(e.index) : points.size();
    if (i < points.size() && points[i].x == e.x) have[i] = true, out.by_index[i] = e;
  }
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!have[i]) todo.push_back(i);
  if (todo.size() < points.size())
    report::printf("  %zu of %zu points from the log %s\n", points.size() - todo.size(), points.size(),
                   log_path.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t done = points.size() - todo.size();
  std::vector<calib::Evaluation> fresh;
  fresh.reserve(todo.size());
  calib::run_batch(points, todo, evaluate, bs, [&](const calib::BatchResult& r) {
    log.append(r.evaluation);
    fresh.push_back(r.evaluation);
    ++done, ++out.new_count;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = elapsed / out.new_count * static_cast<double>(points.size() - done);
    // the point's speed: its runs' particle-steps over its wall time (the seeds side by side)
    const double steps = particle_steps(r.evaluation);
    char speed[96] = "";
    if (!r.evaluation.failed && steps > 0 && r.evaluation.wall_seconds > 0)
      std::snprintf(speed, sizeof speed, "  %.3g M particle-steps in %s (%.2f M/s)", steps / 1e6,
                    hms(r.evaluation.wall_seconds).c_str(), steps / r.evaluation.wall_seconds / 1e6);
    report::printf("  [%zu/%zu] point %zu%s  %s  %s%s  elapsed %s  ETA %s\n", done, points.size(), r.index + 1,
                   g.size > 1 ? (" (rank " + std::to_string(r.rank) + ")").c_str() : "",
                   values_text(names, r.evaluation.x).c_str(),
                   r.evaluation.failed ? ("FAILED: " + r.evaluation.message).c_str() : describe(r.evaluation).c_str(),
                   speed, hms(elapsed).c_str(), hms(eta).c_str());
    if (!r.evaluation.notes.empty()) report::printf("    note: %s\n", r.evaluation.notes.c_str());
  });
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& e : fresh) out.by_index[static_cast<std::size_t>(e.index)] = e;
  return out;
}

}  // namespace demcal::engine
