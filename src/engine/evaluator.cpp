// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/evaluator.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <thread>

#include "calib/batch.hpp"
#include "core/cancel.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/checkpoint.hpp"

namespace demcal::engine {

using namespace demcal::experiments;  // the experiments this reader and runner serve

namespace {

// FNV-1a: a stable file-name hash of the packing key (the full key is compared on load).
std::string short_hash(const std::string& text) {
  const std::uint64_t h = fnv1a(text.data(), text.size());
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void add_note(std::string& notes, const std::string& note) {
  if (!note.empty()) notes += (notes.empty() ? "" : "; ") + note;
}

}  // namespace

namespace {
// read_checkpoint fills the markers asked for; a file written before packing_wall_s was always
// written (the store's) has only its key
World read_keyed(const std::string& path, io::CheckpointMeta& meta) {
  meta.extra = {{"packing_key", ""}, {"packing_wall_s", ""}};
  try {
    return io::read_checkpoint(path, &meta);
  } catch (const InputError&) {
    meta.extra = {{"packing_key", ""}};
    return io::read_checkpoint(path, &meta);
  }
}
}  // namespace

std::optional<KeyedPacking> read_keyed_packing(const std::string& path, const std::string& key) {
  io::CheckpointMeta meta;
  World w = read_keyed(path, meta);
  if (meta.extra["packing_key"] != key) return std::nullopt;
  const std::string& s = meta.extra["packing_wall_s"];
  return KeyedPacking{std::move(w), s.empty() ? NAN : std::stod(s)};
}

std::string keyed_packing_key(const std::string& path) {
  io::CheckpointMeta meta;
  read_keyed(path, meta);
  return meta.extra["packing_key"];
}

void write_keyed_packing(const std::string& path, const World& w, const std::string& key,
                         const std::string& config_text, double made_seconds) {
  io::CheckpointMeta meta;
  meta.config_text = config_text;
  meta.extra["packing_key"] = key;
  meta.extra["packing_wall_s"] = "";
  if (std::isfinite(made_seconds)) {
    char ws[32];
    std::snprintf(ws, sizeof ws, "%.3f", made_seconds);
    meta.extra["packing_wall_s"] = ws;
  }
  io::write_checkpoint(path, w, meta);
}

KeptPacking keep_packing(const std::string& path, const std::string& key, const std::function<World()>& make,
                         const std::string& config_text, bool must_write) {
  KeptPacking out;
  if (std::filesystem::exists(path)) {
    try {
      if (auto kept = read_keyed_packing(path, key)) {
        out.packing = std::move(*kept);
        out.reused = true;
        return out;
      }
      out.other_inputs = true;
      out.note = path + " was made with other inputs; made again";
    } catch (const InputError& err) {  // damaged or cut short: made again (and rewritten) below
      out.note = std::string("packing unreadable, made again: ") + err.what();
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  out.packing.world = make();
  out.packing.made_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto write = [&] {
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir);
    write_keyed_packing(path, out.packing.world, key, config_text, out.packing.made_seconds);
  };
  if (must_write)
    write();
  else
    add_note(out.note, side_file("packing " + path, write));
  return out;
}

PackingStore::PackingStore(std::string dir) : dir_(std::move(dir)) {
  if (dir_.empty()) return;
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  const fs::path probe = fs::path(dir_) / (".write_probe_" + std::to_string(::getpid()));
  bool ok = !ec && fs::is_directory(dir_);
  if (ok) {
    ok = static_cast<bool>(std::ofstream(probe) << "probe");
    fs::remove(probe, ec);
  }
  if (!ok)
    throw InputError("packing directory '" + dir_ +
                     "' cannot be written (read-only, not a directory, or no permission): the packings would not "
                     "be kept; give a writable directory, or none");
}

World PackingStore::packing_for(const Experiment& e, bool& reused, std::string& notes,
                                const StageProgress& progress) const {
  reused = false;
  if (dir_.empty()) return e.prepare(progress);
  const std::string key = e.packing_key();
  const std::string path = dir_ + "/packing_seed" + std::to_string(e.seed()) + "_" + short_hash(key) + ".h5";
  KeptPacking kept = keep_packing(path, key, [&] { return e.prepare(progress); });
  reused = kept.reused;
  if (kept.other_inputs)  // not a fault: a study of other inputs shares the directory
    std::fprintf(stderr, "note: %s\n", kept.note.c_str());
  else
    add_note(notes, kept.note);
  return std::move(kept.packing.world);
}

SeedEvaluator::SeedEvaluator(SeedEvaluatorSettings s) : s_(std::move(s)), store_(s_.packing_dir) {
  if (s_.seeds.empty()) throw InputError("evaluation: seeds must list at least one seed");
  for (std::size_t i = 0; i < s_.seeds.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (s_.seeds[i] == s_.seeds[j])
        throw InputError("evaluation: seed " + std::to_string(s_.seeds[i]) + " is listed twice (positions " +
                         std::to_string(j + 1) + " and " + std::to_string(i + 1) +
                         "): the same packing twice is not a second realisation");
  if (s_.threads_per_run < 1) throw InputError("evaluation: threads_per_run must be >= 1");
  if (s_.parallel_runs < 0) throw InputError("evaluation: parallel_runs must be >= 0 (0 = cores / threads_per_run)");
}

int SeedEvaluator::concurrent_runs() const {
  const int cores = omp_get_num_procs();
  const int p = s_.parallel_runs > 0 ? s_.parallel_runs : std::max(1, cores / s_.threads_per_run);
  return std::min<int>(p, static_cast<int>(s_.seeds.size()));
}

namespace {

// Every rank's seed runs to every rank (spread_over_ranks): each as an Evaluation message (index =
// the seed's position; the scalars as one-value measurements; values = {packing re-used}).
void gather_seed_runs(std::vector<SeedRun>& out, const std::vector<std::size_t>& mine) {
  std::string bytes;
  for (std::size_t k : mine) {
    const SeedRun& r = out[k];
    Evaluation e;
    e.index = static_cast<std::int64_t>(k);
    e.seeds = {r.seed};
    e.failed = r.failed, e.message = r.message, e.notes = r.notes, e.wall_seconds = r.wall_seconds;
    e.values = {r.packing_reused ? 1.0 : 0.0};
    for (const auto& [name, v] : r.measurements.scalars) e.measurements[name] = {v};
    const std::string m = pack_evaluation(e);
    const std::uint64_t n = m.size();
    bytes.append(reinterpret_cast<const char*>(&n), sizeof n).append(m);
  }
  for (const std::string& from : calib::all_gather(bytes))
    for (std::size_t at = 0; at < from.size();) {
      std::uint64_t n = 0;
      std::memcpy(&n, from.data() + at, sizeof n);
      const Evaluation e = unpack_evaluation(from.substr(at + sizeof n, n));
      at += sizeof n + n;
      SeedRun& r = out.at(static_cast<std::size_t>(e.index));
      if (std::find(mine.begin(), mine.end(), static_cast<std::size_t>(e.index)) != mine.end()) continue;
      r.ran_here = false;
      r.failed = e.failed, r.message = e.message, r.notes = e.notes, r.wall_seconds = e.wall_seconds;
      r.packing_reused = !e.values.empty() && e.values[0] != 0.0;
      for (const auto& [name, v] : e.measurements)
        if (!v.empty()) r.measurements.scalars[name] = v[0];
    }
}

}  // namespace

std::vector<SeedRun> SeedEvaluator::evaluate(const Experiment& experiment,
                                             const std::function<void(const RunStatus&)>& status,
                                             const std::function<void(const SeedRun&)>& done) const {
  std::vector<SeedRun> out(s_.seeds.size());
  std::atomic<std::size_t> next{0};
  std::mutex lock;
  auto one = [&](SeedRun& o) {
    std::unique_ptr<Experiment> e = experiment.clone();
    e->set_seed(o.seed);
    e->set_threads(s_.threads_per_run);
    StageProgress progress;
    if (status)
      progress = [&, seed = o.seed](const std::string& stage, const World& w) {
        std::lock_guard<std::mutex> g(lock);
        status({seed, stage, w.time});
      };
    const auto t0 = std::chrono::steady_clock::now();
    try {
      World packing = store_.packing_for(*e, o.packing_reused, o.notes, progress);
      o.measurements = e->run(std::move(packing), progress);
      if (!o.measurements.invalid.empty()) o.failed = true, o.message = o.measurements.invalid;
      // the run's own figure (issue 29): its particle-steps (the packing's preparation not counted),
      // logged with the evaluation beside its wall time
      if (o.measurements.particle_steps > 0) o.measurements.scalars["particle_steps"] = o.measurements.particle_steps;
    } catch (const SimulationError& err) {
      o.failed = true, o.message = err.what();
    } catch (const InputError& err) {  // e.g. no flank to fit: a degenerate result for these inputs
      o.failed = true, o.message = err.what();
    }
    o.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // the seeds this process runs: all of them, or under spread_over_ranks seed k on rank k % ranks
  const calib::ProcessGroup& g = calib::process_group();
  const bool spread = s_.spread_over_ranks && g.size > 1;
  std::vector<std::size_t> mine;
  for (std::size_t k = 0; k < s_.seeds.size(); ++k) {
    out[k].seed = s_.seeds[k];
    if (!spread || static_cast<int>(k % static_cast<std::size_t>(g.size)) == g.rank) mine.push_back(k);
  }
  CancelToken* cancel = current_cancel_token();  // the caller's stop request reaches every seed's thread
  auto worker = [&] {
    const CancelScope scope(cancel);
    for (std::size_t j; (j = next++) < mine.size();) {
      one(out[mine[j]]);
      if (done) {
        std::lock_guard<std::mutex> g(lock);
        done(out[mine[j]]);
      }
    }
  };
  const int n = concurrent_runs();
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (spread) gather_seed_runs(out, mine);
  return out;
}

std::string gather_notes(const std::vector<SeedRun>& runs) {
  std::string notes;
  for (const auto& o : runs)
    if (!o.notes.empty()) add_note(notes, "seed " + std::to_string(o.seed) + ": " + o.notes);
  return notes;
}

std::string gather_failures(const std::vector<SeedRun>& runs) {
  std::string f;
  for (const auto& o : runs)
    if (o.failed) add_note(f, "seed " + std::to_string(o.seed) + ": " + o.message);
  return f;
}

std::vector<double> per_seed(const std::vector<SeedRun>& runs, const std::string& measurement) {
  std::vector<double> v;
  for (const auto& o : runs) {
    const auto it = o.measurements.scalars.find(measurement);
    v.push_back(o.failed || it == o.measurements.scalars.end() ? std::numeric_limits<double>::quiet_NaN() : it->second);
  }
  return v;
}

std::string gather_evaluation(const std::vector<SeedRun>& runs, const std::string& measurement, Evaluation& e) {
  for (const auto& o : runs) e.seeds.push_back(o.seed);
  e.values = per_seed(runs, measurement);
  for (const auto& o : runs)
    for (const auto& [name, v] : o.measurements.scalars)
      if (!e.measurements.count(name)) e.measurements[name] = per_seed(runs, name);
  e.notes = gather_notes(runs);
  return gather_failures(runs);
}

}  // namespace demcal::engine
