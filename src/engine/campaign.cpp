// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/campaign.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "calib/batch.hpp"
#include "core/error.hpp"
#include "engine/batch_study.hpp"
#include "engine/campaign_plan.hpp"
#include "engine/case_ensemble.hpp"
#include "engine/case_run.hpp"
#include "engine/output_dir.hpp"
#include "engine/report.hpp"
#include "engine/runner.hpp"
#include "engine/scaling.hpp"
#include "io/realisations_reader.hpp"
#include "io/toml_reader.hpp"
#include "version.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string rel_to(const std::string& base, const std::string& p) {
  return fs::path(p).is_relative() ? (fs::path(base).parent_path() / p).lexically_normal().string() : p;
}

std::string toml_text(const toml::table& t) {
  std::ostringstream s;
  s << t;
  return s.str();
}

}  // namespace

CampaignConfig read_campaign(const std::string& path) {
  const std::string text = io::read_config_file(path);
  toml::table root = io::parse_toml(text, path);
  io::Reader top(root, path);
  CampaignConfig c;
  c.source = path;
  const toml::table* ct = top.table("campaign");
  if (!ct) top.fail("campaign", "missing: a campaign needs a [campaign] table");
  io::Reader r(*ct, path + ", [campaign]");
  c.title = r.string("title", c.title);
  c.findings = rel_to(path, r.string("findings", "findings.toml"));
  c.threads = static_cast<int>(r.integer("threads_per_realisation", 1, 1, 256));
  c.slots = static_cast<int>(r.integer("slots", 0, 0, 4096));
  r.finish();
  if (!fs::exists(c.findings)) r.fail("findings", "no file '" + c.findings + "'");
  if (const toml::table* e = top.table("evaluation")) c.evaluation_toml = toml_text(*e);
  if (const toml::table* k = top.table("calibration")) {
    io::Reader kr(*k, path + ", [calibration]");
    c.calibration = rel_to(path, kr.string("config"));
    c.feed_mu_r = kr.boolean("feed_mu_r", false);
    kr.finish();
    if (!fs::exists(c.calibration)) kr.fail("config", "no file '" + c.calibration + "'");
  }
  for (const char* part : {"cases", "scaling"})
    if (const toml::table* t = top.table(part)) {
      io::Reader pr(*t, path + ", [" + std::string(part) + "]");
      for (const std::string& f : pr.strings("configs", 0)) {
        const std::string p = rel_to(path, f);
        if (!fs::exists(p)) pr.fail("configs", "no file '" + p + "'");
        (std::string(part) == "cases" ? c.cases : c.scaling).push_back(p);
      }
      pr.finish();
    }
  if (const toml::table* t = top.table("comparison")) {
    io::Reader cr(*t, path + ", [comparison]");
    c.comparison = cr.boolean("enabled", true);
    cr.finish();
  }
  if (const toml::table* o = top.table("output")) {
    io::Reader orr(*o, path + ", [output]");
    c.directory = orr.string("directory", c.directory);
    orr.finish();
  }
  top.finish();
  if (c.cases.empty() && c.scaling.empty() && c.calibration.empty())
    throw InputError(path + ": names no study ([calibration] config, [cases] or [scaling] configs)");
  return c;
}

namespace {

// The case with the campaign's realisations ([evaluation], seeds from the case's own seed).
void apply_evaluation(SinkholeCase& c, const std::string& evaluation_toml) {
  if (evaluation_toml.empty()) return;
  const toml::table t = io::parse_toml(evaluation_toml, "the campaign's [evaluation]");
  io::Reader r(t, "the campaign's [evaluation]");
  c.realisations = io::read_realisations(r, c.realisations, c.spec.seed, sinkhole_summary_measurements());
  r.finish();
}

std::string stem(const std::string& p) { return fs::path(p).stem().string(); }

}  // namespace

std::vector<CampaignEnsemble> campaign_ensembles(const CampaignConfig& c, const std::string& out, double mu_r) {
  std::vector<CampaignEnsemble> all;
  const std::string fed = std::isnan(mu_r) ? "" : "_mu_r_" + std::to_string(mu_r).substr(0, 6);
  for (const std::string& p : c.cases) {
    SinkholeCase k = load_sinkhole_case(io::read_config_file(p), p);
    apply_evaluation(k, c.evaluation_toml);
    if (!std::isnan(mu_r)) k.spec.rolling_friction = mu_r;
    all.push_back({"cases", stem(p), std::move(k), (fs::path(out) / ("cases" + fed) / stem(p)).string()});
  }
  for (const std::string& p : c.scaling) {
    const std::string dir = (fs::path(out) / ("scaling" + fed) / stem(p)).string();
    for (ScaledCase& s : scaling_cases(p, dir, c.evaluation_toml)) {
      if (!std::isnan(mu_r)) s.c.spec.rolling_friction = mu_r;
      all.push_back({"scaling", stem(p) + "/" + fs::path(s.dir).filename().string(), std::move(s.c), s.dir});
    }
  }
  for (const CampaignEnsemble& e : all)  // said here, on the main thread, before anything runs
    if (!e.c.is_ensemble())
      throw InputError(e.c.source + ": runs one realisation; give " + c.source +
                       " an [evaluation] (e.g. realisations = 5, or a precision rule) or the case one of its own");
  return all;
}

namespace {

// The calibration (every rank, as `demcal calibrate` under mpirun) and its answer, when fed.
double run_calibration_part(const CampaignConfig& c, const std::string& out, const CampaignOptions& o) {
  if (c.calibration.empty()) return NAN;
  const std::string dir = (fs::path(out) / "calibration").string();
  if (!o.report_only) {
    report::printf("\n== campaign: the angle-of-repose calibration (%s) -> %s\n", c.calibration.c_str(), dir.c_str());
    StudyOptions so;
    so.config = c.calibration, so.out_dir = dir, so.quiet = o.quiet;
    so.resume = fs::exists(fs::path(dir) / "evaluations.csv");
    if (const int rc = run_calibrate(so); rc != 0)
      throw SimulationError("campaign: the calibration ended with status " + std::to_string(rc), 0);
  }
  if (!c.feed_mu_r) return NAN;
  const CalibrationAnswer a = read_calibration_answer(dir);
  if (std::isnan(a.value)) throw InputError(dir + "/result.toml: no rolling_friction to feed the cases with");
  return a.value;
}

// One realisation of a task, with its wall time.
double run_task(const std::vector<CampaignEnsemble>& all, const RealisationTask& t, int threads) {
  const CampaignEnsemble& e = all[t.ensemble];
  const auto ts = Clock::now();
  CaseRunOptions ro;
  ro.quiet = true, ro.threads = threads;
  run_case_realisation(t.reuse_from.empty() ? e.c : with_reused_fit(e.c, t.reuse_from), ro, t.seed, t.dir);
  return since(ts);
}

// What a finished realisation says and counts (and the kill test's fault after the N-th).
struct Finisher {
  const std::vector<CampaignEnsemble>& all;
  CampaignTimes& times;
  const char* kill_after = std::getenv("DEMCAL_FAULT_KILL_AFTER_REALISATIONS");
  long finished = 0;
  void operator()(const RealisationTask& t, double wall, int rank, double since_start) {
    const CampaignEnsemble& e = all[t.ensemble];
    times.add(e.part, wall, 1);
    // the realisations' elapsed time up to this one, logged now: a kill loses only what follows
    times.add("realisations (elapsed)", std::max(0.0, since_start - times.wall_of("realisations (elapsed)")), 0);
    report::printf("   finished %s seed %llu in %s (rank %d; %s since the realisations began)\n", e.name.c_str(),
                   static_cast<unsigned long long>(t.seed), hms(wall).c_str(), rank, hms(since_start).c_str());
    if (kill_after && ++finished == std::strtol(kill_after, nullptr, 10)) ::kill(::getpid(), SIGKILL);
  }
};

// One process: its slots take the next task the plan allows the moment one is free (a later
// realisation of an ensemble starts as soon as the first has finished its fit), so no slot waits
// for a round to end. What each realisation gives is the same whatever the order: it depends on its
// case, its seed and the first realisation's fit only.
void run_realisations_here(const std::vector<CampaignEnsemble>& all, const CampaignConfig& c, Finisher& done) {
  calib::BatchSettings bs;
  bs.slots = c.slots, bs.threads_per_evaluation = c.threads;
  const int slots = calib::batch_slots(bs);
  std::mutex m;
  std::condition_variable cv;
  std::set<std::string> running;
  std::exception_ptr error;
  const auto t0 = Clock::now();
  auto worker = [&] {
    std::unique_lock<std::mutex> lock(m);
    for (;;) {
      if (error) return;
      std::optional<RealisationTask> next;
      try {  // a summary that cannot be read: the campaign stops with its message, as any error
        for (const RealisationTask& t : plan_round(all))
          if (!running.count(t.dir)) {
            next = t;
            break;
          }
      } catch (...) {
        error = std::current_exception();
        cv.notify_all();
        return;
      }
      if (!next) {
        if (running.empty()) return;  // nothing left, nothing that could free more
        // woken when one finishes, and now and then to plan again: a first realisation whose
        // packing is done lets its ensemble's later ones start while it drains
        cv.wait_for(lock, std::chrono::seconds(15));
        continue;
      }
      running.insert(next->dir);
      report::printf("   started %s seed %llu\n", all[next->ensemble].name.c_str(),
                     static_cast<unsigned long long>(next->seed));
      lock.unlock();
      double wall = 0;
      std::exception_ptr failed;
      try {
        wall = run_task(all, *next, c.threads);
      } catch (...) {
        failed = std::current_exception();
      }
      lock.lock();
      running.erase(next->dir);
      if (failed && !error) {
        error = failed;
        report::eprintf(
            "demcal: campaign: %s seed %llu failed; the realisations running beside it finish, then the "
            "campaign stops with its message\n",
            all[next->ensemble].name.c_str(), static_cast<unsigned long long>(next->seed));
      }
      if (!failed) done(*next, wall, 0, since(t0));
      cv.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < slots; ++k) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

// Runs the realisations the plan asks for: on one process as slots come free; across MPI ranks
// round by round (calib::run_batch), every rank planning the same round from the shared folder.
void run_realisations(const std::vector<CampaignEnsemble>& all, const CampaignConfig& c, CampaignTimes& times) {
  Finisher done{all, times};
  if (calib::process_group().size == 1) return run_realisations_here(all, c, done);
  const auto t_start = Clock::now();
  for (int round = 1;; ++round) {
    const std::vector<RealisationTask> tasks = plan_round(all);
    if (tasks.empty()) break;
    report::printf("\n== campaign round %d: %zu realisations (", round, tasks.size());
    for (std::size_t k = 0; k < tasks.size(); ++k)
      report::printf("%s%s seed %llu", k ? ", " : "", all[tasks[k].ensemble].name.c_str(),
                     static_cast<unsigned long long>(tasks[k].seed));
    report::printf(")\n");
    std::vector<calib::BatchPoint> points;
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < tasks.size(); ++k) points.push_back({k, {}}), todo.push_back(k);
    calib::BatchSettings bs;
    bs.slots = c.slots, bs.threads_per_evaluation = c.threads;
    calib::run_batch(
        points, todo,
        [&](const calib::BatchPoint& p) {
          Evaluation ev;
          ev.wall_seconds = run_task(all, tasks[p.index], c.threads);
          return ev;
        },
        bs,
        [&](const calib::BatchResult& r) {
          const RealisationTask& t = tasks[r.index];
          if (r.evaluation.failed)
            throw SimulationError(
                "campaign: " + all[t.ensemble].name + " seed " + std::to_string(t.seed) + ": " + r.evaluation.message,
                0);
          done(t, r.evaluation.wall_seconds, r.rank, since(t_start));
        });
    calib::barrier();
  }
}

// Each finished ensemble's tables and pictures, and the scaling tables (all read back).
void summarise(const std::vector<CampaignEnsemble>& all, const CampaignConfig& c) {
  const report::Sink outer = report::installed();  // errors still reach the caller's sink
  const report::ScopedSink quiet([outer](report::Channel ch, std::string_view s) {
    if (ch == report::Channel::Error && outer) outer(ch, s);
  });
  for (const CampaignEnsemble& e : all) {
    if (e.part != "cases" || !progress_of(e).complete) continue;  // --report-only: the unfinished are not run
    CaseRunOptions ro;
    ro.out_dir = e.dir, ro.quiet = true, ro.threads = c.threads;
    if (const int rc = run_sinkhole_case(e.c, ro); rc != 0)
      throw SimulationError("campaign: the ensemble of " + e.name + " ended with status " + std::to_string(rc), 0);
  }
  for (const std::string& p : c.scaling) {
    bool complete = true;
    for (const CampaignEnsemble& e : all)
      if (e.part == "scaling" && e.name.rfind(stem(p) + "/", 0) == 0) complete = complete && progress_of(e).complete;
    if (!complete) continue;
    ScalingOptions so;
    so.config = p, so.quiet = true, so.threads = c.threads, so.evaluation_toml = c.evaluation_toml;
    for (const CampaignEnsemble& e : all)
      if (e.part == "scaling" && e.name.rfind(stem(p) + "/", 0) == 0) so.out_dir = fs::path(e.dir).parent_path();
    if (const int rc = run_scaling(so); rc != 0)
      throw SimulationError("campaign: the scaling study " + p + " ended with status " + std::to_string(rc), 0);
  }
}

}  // namespace

void parse_shard(const std::string& text, CampaignOptions& o) {
  const auto slash = text.find('/');
  try {
    std::size_t a = 0, b = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    const long k = std::stol(text.substr(0, slash), &a), n = std::stol(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1 || n < 1 || n > 100000 || k < 0 || k >= n)
      throw std::invalid_argument("range");
    o.shard = static_cast<int>(k), o.shards = static_cast<int>(n);
  } catch (const std::exception&) {
    throw InputError("--shard '" + text + "': expected K/N with 0 <= K < N (e.g. 3/18: the 4th of 18 array tasks)");
  }
}

int run_campaign(const CampaignOptions& o) {
  const auto t_start = Clock::now();
  const CampaignConfig c = read_campaign(o.config);
  const std::string out = o.out_dir.empty() ? c.directory : o.out_dir;
  fs::create_directories(out);
  const calib::ProcessGroup& g = calib::process_group();
  // a shard (or an --only run) locks a folder of its own: they share the output folder
  const bool partial = o.shards > 1 || !o.only.empty();
  std::optional<DirectoryLock> lock;
  const fs::path own = o.shards > 1      ? fs::path(out) / (".shard_" + std::to_string(o.shard))
                       : !o.only.empty() ? fs::path(out) / ".only"
                                         : fs::path(out);
  fs::create_directories(own);
  if (g.is_root()) lock.emplace(own);
  // the other ranks say nothing (rank 0 hears of every realisation), errors excepted
  std::optional<report::ScopedSink> mute;
  if (!g.is_root())
    mute.emplace([outer = report::installed()](report::Channel ch, std::string_view s) {
      if (ch == report::Channel::Error && outer) outer(ch, s);
    });
  report::printf("demcal %s campaign %s -> %s: %zu cases, %zu scaling studies%s; %d rank(s)\n", DEMCAL_VERSION,
                 o.config.c_str(), out.c_str(), c.cases.size(), c.scaling.size(),
                 c.calibration.empty() ? "" : ", the calibration", g.size);
  check_findings(c, campaign_ensembles(c, out));  // a mistyped finding is said before hours of work
  // a case by its name, a scaling study as scaling/<name> (all its factors) or scaling/<name>/S<S>
  auto full_name = [](const CampaignEnsemble& e) { return e.part == "scaling" ? "scaling/" + e.name : e.name; };
  auto named = [&](const std::string& n) {
    for (const std::string& x : o.only)
      if (x == n || n.rfind(x + "/", 0) == 0) return true;
    return false;
  };
  const bool calibrate = o.only.empty() ? o.shard == 0 : named("calibration");
  CampaignTimes times = g.is_root() ? campaign_times(out) : CampaignTimes{};
  auto t0 = Clock::now();
  const double mu_r = calibrate ? run_calibration_part(c, out, o) : NAN;
  if (!calibrate && c.feed_mu_r && !c.calibration.empty())
    throw InputError(c.source +
                     ": feed_mu_r needs the calibration first: run shard 0 (or the whole campaign) before "
                     "the other shards");
  times.add("calibration", c.calibration.empty() || o.report_only || !calibrate ? 0.0 : since(t0), 0);
  std::vector<CampaignEnsemble> all = campaign_ensembles(c, out, mu_r);
  if (partial) {
    std::vector<CampaignEnsemble> mine;
    for (std::size_t k = 0; k < all.size(); ++k)
      if (o.only.empty() ? static_cast<int>(k % static_cast<std::size_t>(o.shards)) == o.shard
                         : named(full_name(all[k])))
        mine.push_back(std::move(all[k]));
    for (const std::string& x : o.only) {
      bool found = x == "calibration" && !c.calibration.empty();
      for (const auto& e : mine) found = found || full_name(e) == x || full_name(e).rfind(x + "/", 0) == 0;
      if (!found) throw InputError("--only '" + x + "': not an ensemble (nor the calibration) of " + c.source);
    }
    all = std::move(mine);
  }
  t0 = Clock::now();
  if (!o.report_only) run_realisations(all, c, times);
  // the rest of the realisations' elapsed time (after the last one that finished)
  times.add("realisations (elapsed)", std::max(0.0, since(t0) - times.wall_of("realisations (elapsed)")), 0);
  if (!g.is_root()) return 0;
  if (partial) {
    times.add("campaign (this invocation)", since(t_start), 0);  // the shards share the log, a row each
    report::printf(
        "\n%s: its %zu ensembles are finished; write the report with `demcal campaign %s -o %s "
        "--report-only`\n",
        o.only.empty() ? ("shard " + std::to_string(o.shard) + " of " + std::to_string(o.shards)).c_str() : "--only",
        all.size(), o.config.c_str(), out.c_str());
    return 0;
  }
  t0 = Clock::now();
  summarise(all, c);
  times.add("summaries", since(t0), 0);
  times.add("campaign (this invocation)", since(t_start), 0);
  write_campaign_report(c, all, out, mu_r);
  report::printf("\nwrote %s/REPORT.md, REPORT.pdf, verdicts.toml, campaign_log.csv; %s in this invocation\n",
                 out.c_str(), hms(since(t_start)).c_str());
  return 0;
}

}  // namespace demcal::engine
