// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal run`: executes the stages of a scene with progress on the terminal, snapshots (HDF5 +
// XDMF), a time series (CSV), periodic checkpoints and `--resume`.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <sstream>

#include "engine/report.hpp"
#include "engine/runner.hpp"
#include "engine/case_run.hpp"
#include "engine/output_dir.hpp"
#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/scene_config.hpp"
#include "io/snapshot.hpp"
#include "io/toml_reader.hpp"
#include "engine/sinkhole_case.hpp"
#include "core/replaced_file.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double removed_mass(const World& w) {
  double m = 0.0;
  for (const auto& r : w.removed) m += r.mass;
  return m;
}

std::string seconds_text(double s) {
  char b[64];
  if (s < 120)
    std::snprintf(b, sizeof b, "%.0f s", s);
  else
    std::snprintf(b, sizeof b, "%.1f min", s / 60);
  return b;
}

const char* action_name(io::StageAction a) {
  switch (a) {
    case io::StageAction::Insert:
      return "insert";
    case io::StageAction::Settle:
      return "settle";
    case io::StageAction::Run:
      return "run";
    case io::StageAction::OpenHole:
      return "open_hole";
    case io::StageAction::RemoveWall:
      return "remove_wall";
    case io::StageAction::MoveWall:
      return "move_wall";
    case io::StageAction::DeleteAbove:
      return "delete_above";
  }
  return "?";
}

// The lines of a CSV file this run wrote before it was stopped that a resumed run keeps: the
// header, then the rows whose `keep` says so, dropping a torn last row (cut by the kill: it has
// fewer fields than the header, or no line end).
void keep_rows(const fs::path& file, const std::function<bool(const std::string& row, std::size_t index)>& keep) {
  if (!fs::exists(file)) return;
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  in.close();
  std::string kept;
  std::size_t fields = 0, index = 0;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) break;  // no line end: torn
    const std::string line = text.substr(at, end - at);
    at = end + 1;
    const std::size_t n = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (fields == 0) {
      fields = n;
      kept += line + '\n';
      continue;
    }
    if (n != fields) break;
    if (keep(line, index++)) kept += line + '\n';
  }
  replace_file(file, kept);
}

// One `demcal run` of a scene: its outputs in one directory, the stages one after another, a
// checkpoint at each stage's end and every checkpoint_interval seconds of wall time.
class SceneRun {
 public:
  SceneRun(const RunOptions& o, io::Scene& scene, const fs::path& out)
      : o_(o), scene_(scene), out_(out), ckpt_((out / "checkpoint.h5").string()), sim_(std::move(scene.sim)) {
    start_or_resume();
    steps_at_print_ = sim_.world().step;
    if (o.threads > 0) sim_.mutable_world().settings.threads = o.threads;
    open_outputs();
  }

  // Runs the stages that are left; a simulation that fails leaves its state for inspection.
  void run() {
    try {
      for (stage_ = first_stage_; stage_ < scene_.stages.size(); ++stage_) run_stage(scene_.stages[stage_]);
    } catch (const SimulationError& e) {
      // Keep the state that failed for inspection (ParaView), and say where it is; the last good
      // checkpoint is untouched, so --resume (after fixing the cause) restarts from it.
      series_.flush();
      io::SnapshotWriter failed((out_ / "failed_state").string(), true);
      failed.write(sim_.world());
      throw SimulationError(std::string(e.what()) + "\n  the failing state is in " + failed.xdmf_path() +
                                "; the last checkpoint " + ckpt_ + " is intact",
                            e.step());
    }
  }

  void print_summary() const {
    const World& w = sim_.world();
    const double total = std::chrono::duration<double>(Clock::now() - t_wall0_).count();
    const PhaseTimes& pt = sim_.phase_times();
    report::printf("done: t = %.6g s simulated in %s wall (%d threads), %lld steps of dt = %.4g s\n", w.time,
                   seconds_text(total).c_str(), sim_.threads(), static_cast<long long>(w.step), w.dt);
    std::size_t sunk = 0, left_domain = 0, deleted = 0;
    for (const auto& r : w.removed) (r.sink >= 0 ? sunk : r.sink == -1 ? left_domain : deleted)++;
    report::printf(
        "  particles: %zu in the box; removed %zu through sinks, %zu leaving the domain, %zu deleted by stages (%.4g "
        "kg in all)\n",
        w.particles.size(), sunk, left_domain, deleted, removed_mass(w));
    report::printf("  time split: neighbours %.1f s, forces %.1f s, integration %.1f s (stepping %.1f s in all)\n",
                   pt.neighbour, pt.force, pt.integrate, pt.stepping);
    report::printf("  particle_steps: %.6g, particle_steps_per_second: %.4g (stepping time), %.4g (whole run)\n",
                   pt.particle_steps, pt.particle_steps / pt.stepping, pt.particle_steps / total);
    report::printf("  output: %s (%d snapshots; open %s in ParaView), %s, %s, %s\n", snaps_->h5_path().c_str(),
                   snaps_->count(), snaps_->xdmf_path().c_str(), (out_ / "series.csv").c_str(),
                   (out_ / "stages.csv").c_str(), ckpt_.c_str());
  }

 private:
  template <typename... Args>
  void say(const char* fmt, Args... args) const {
    if (!o_.quiet) {
      report::printf(fmt, args...);
    }
  }

  void start_or_resume() {
    if (!o_.resume) {
      replace_file(out_ / "config.toml", scene_.text);
      say("demcal run: %s\n", scene_.source.c_str());
      return;
    }
    io::CheckpointMeta meta;
    meta.extra = {{"stage", ""}, {"stage_start", ""}};
    World w = io::read_checkpoint(ckpt_, &meta);
    if (meta.config_text != scene_.text)
      throw InputError("--resume: the config differs from the one '" + ckpt_ +
                       "' was made with; resume with the same config or start a new run in another directory");
    sim_ = Simulation(std::move(w));
    first_stage_ = std::stoul(meta.extra["stage"]);
    stage_start_ = std::stod(meta.extra["stage_start"]);
    say("resuming '%s' at stage %zu of %zu, t = %.6g s, %zu particles\n", scene_.source.c_str(), first_stage_ + 1,
        scene_.stages.size(), sim_.world().time, sim_.world().particles.size());
  }

  void open_outputs() {
    // A resumed run drops what was written after its checkpoint: it is about to produce it again.
    const double t_resume = sim_.world().time;
    snaps_.emplace((out_ / "snapshots").string(), scene_.output.contacts, o_.resume, t_resume);
    // Every row up to the checkpoint is on disk (the series is flushed before each checkpoint).
    if (o_.resume) {
      const double half_step = 0.5 * sim_.world().dt;  // the printed time is rounded
      keep_rows(out_ / "series.csv", [&](const std::string& row, std::size_t) {
        return std::stod(row.substr(0, row.find(','))) <= t_resume + half_step;
      });
      keep_rows(out_ / "stages.csv", [&](const std::string&, std::size_t k) { return k < first_stage_; });
    }
    const auto mode = o_.resume ? std::ios::app : std::ios::trunc;
    series_.open(out_ / "series.csv", mode);
    series_.precision(10);
    if (!o_.resume)
      series_ << "time_s,stage,particles,removed,removed_mass_kg,kinetic_energy_J,rms_speed_m_s,contacts\n";
    // stages.csv gets each stage's row the moment it ends (before the checkpoint that passes it)
    stages_.open(out_ / "stages.csv", mode);
    if (!o_.resume) stages_ << "stage,action,end_time_s,particles,removed,wall_s\n" << std::flush;
  }

  void check_written(std::ofstream& f, const char* name) const {
    if (!f) throw OutputError("cannot write '" + (out_ / name).string() + "' (disk full or a file-size limit?)");
  }

  void checkpoint(std::size_t stage_index, double start) {
    series_.flush();  // the rows up to this state are on disk before the state that resumes after them
    check_written(series_, "series.csv");
    char exact[64];
    std::snprintf(exact, sizeof exact, "%.17g", start);  // round-trips the double
    io::write_checkpoint(ckpt_, sim_.world(),
                         {scene_.text, {{"stage", std::to_string(stage_index)}, {"stage_start", exact}}});
    t_last_ckpt_ = Clock::now();
  }

  void print_progress(const World& w, Clock::time_point now) {
    const double since = std::chrono::duration<double>(now - t_last_print_).count();
    if (since < 2.0 || o_.quiet) return;
    const io::Stage& s = scene_.stages[stage_];
    const double rate = (w.step - steps_at_print_) * static_cast<double>(w.particles.size()) / since;
    const double sim_rate = (w.step - steps_at_print_) * w.dt / since;
    const double left = stage_end_estimate_ - w.time;
    report::printf(
        "  [%zu/%zu %s] t = %.4f s | %zu particles, %zu removed | rms speed %.2e m/s | %.2f M particle-steps/s | "
        "stage ETA %s%s\n",
        stage_ + 1, scene_.stages.size(), s.name.c_str(), w.time, w.particles.size(), w.removed.size(), rms_speed(w),
        rate / 1e6, s.action == io::StageAction::Settle ? "<= " : "",
        seconds_text(left > 0 ? left / sim_rate : 0).c_str());
    t_last_print_ = now;
    steps_at_print_ = w.step;
  }

  // The series, the snapshots and the progress line with its periodic checkpoint: set once, before
  // the first stage that advances time.
  void set_observers() {
    if (observers_set_) return;
    observers_set_ = true;
    const double dt = sim_.time_step();
    const int every_series = std::max(1, static_cast<int>(std::lround(1e-3 / dt)));
    sim_.add_observer(every_series, [this](const World& w) {
      series_ << w.time << ',' << '"' << scene_.stages[stage_].name << '"' << ',' << w.particles.size() << ','
              << w.removed.size() << ',' << removed_mass(w) << ',' << sim_.kinetic_energy() << ',' << rms_speed(w)
              << ',' << sim_.contact_count() << '\n';
    });
    if (scene_.output.snapshot_interval > 0)
      sim_.add_observer(std::max(1, static_cast<int>(std::lround(scene_.output.snapshot_interval / dt))),
                        [this](const World& w) { snaps_->write(w); });
    sim_.add_observer(200, [this](const World& w) {
      const auto now = Clock::now();
      print_progress(w, now);
      if (std::chrono::duration<double>(now - t_last_ckpt_).count() >= scene_.output.checkpoint_interval)
        checkpoint(stage_, stage_start_);
    });
  }

  void settle(const io::Stage& s) {
    set_observers();
    stage_end_estimate_ = stage_start_ + s.max_time;
    const double left = stage_start_ + s.max_time - sim_.world().time;
    const double start = stage_start_;
    const bool rest = sim_.run_until(
        [&](const World& ww) { return ww.time - start >= s.min_time && rms_speed(ww) < s.rest_velocity; }, left, 100);
    if (rest)
      say("  at rest after %.4g s (rms speed %.3g m/s < %.3g)\n", sim_.world().time - stage_start_,
          rms_speed(sim_.world()), s.rest_velocity);
    else
      say("  note: not at rest after max_time = %.4g s (rms speed %.3g m/s, asked < %.3g); continuing\n", s.max_time,
          rms_speed(sim_.world()), s.rest_velocity);
  }

  // The stage's own work (what its action does); the bookkeeping around it is run_stage's.
  void act(const io::Stage& s) {
    World& w = sim_.mutable_world();
    switch (s.action) {
      case io::StageAction::Insert: {
        const InsertReport r = insert_particles(sim_, s.insert);
        say("  inserted %lld spheres (%.3g m^3 of solid), %zu in total\n", r.placed, r.solid_volume,
            sim_.world().particles.size());
        break;
      }
      case io::StageAction::Settle:
        settle(s);
        break;
      case io::StageAction::Run:
        set_observers();
        stage_end_estimate_ = stage_start_ + s.duration;
        sim_.run_for(stage_start_ + s.duration - w.time);
        break;
      case io::StageAction::OpenHole:
        try {
          sim_.open_hole_at(sim_.wall_index(s.wall), w.time);
        } catch (const InputError& e) {
          throw InputError("stage '" + s.name + "': " + e.what());
        }
        say("  hole of '%s' open from t = %.6g s\n", s.wall.c_str(), w.time);
        break;
      case io::StageAction::RemoveWall:
        sim_.remove_wall_at(sim_.wall_index(s.wall), w.time);
        break;
      case io::StageAction::MoveWall:
        sim_.move_wall(sim_.wall_index(s.wall), s.velocity, w.time, w.time + s.duration);
        break;
      case io::StageAction::DeleteAbove: {
        const double z = s.z;
        const std::size_t n = sim_.remove_particles([z](const World& ww, int i) { return ww.particles.x[i].z > z; });
        say("  removed %zu particles above z = %.4g m, %zu left\n", n, z, sim_.world().particles.size());
        break;
      }
    }
  }

  void run_stage(const io::Stage& s) {
    World& w = sim_.mutable_world();
    const bool fresh_stage = stage_ != first_stage_ || !o_.resume;
    if (fresh_stage) stage_start_ = w.time;
    const auto t_stage = Clock::now();
    say("stage %zu/%zu '%s' (%s) at t = %.6g s\n", stage_ + 1, scene_.stages.size(), s.name.c_str(),
        action_name(s.action), w.time);
    if (fresh_stage && s.name == scene_.output.displacement_from) {
      for (std::size_t i = 0; i < w.particles.size(); ++i) w.particles.x_origin[i] = w.particles.x[i];
      say("  displacements count from here (t = %.6g s; [output] displacement_from)\n", w.time);
    }
    act(s);
    const double wall_s = std::chrono::duration<double>(Clock::now() - t_stage).count();
    stages_ << '"' << s.name << "\"," << action_name(s.action) << ',' << sim_.world().time << ','
            << sim_.world().particles.size() << ',' << sim_.world().removed.size() << ',' << wall_s << '\n'
            << std::flush;
    check_written(stages_, "stages.csv");
    if (sim_.world().particles.size() > 0) snaps_->write(sim_.world());  // replaces one at the same time
    checkpoint(stage_ + 1, sim_.world().time);
  }

  const RunOptions& o_;
  io::Scene& scene_;
  const fs::path out_;
  const std::string ckpt_;
  Simulation sim_;
  std::size_t first_stage_ = 0, stage_ = 0;
  double stage_start_ = 0.0;
  double stage_end_estimate_ = 0.0;  // simulated time the current stage ends at (upper bound)
  std::optional<io::SnapshotWriter> snaps_;
  std::ofstream series_, stages_;
  Clock::time_point t_wall0_ = Clock::now(), t_last_print_ = Clock::now(), t_last_ckpt_ = Clock::now();
  std::int64_t steps_at_print_ = 0;
  bool observers_set_ = false;
};

}  // namespace

int run_file(const RunOptions& o) {
  if (!o.config.empty()) {
    const std::string text = io::read_config_file(o.config);
    if (engine::is_sinkhole_case(text))
      return run_sinkhole_case(engine::load_sinkhole_case(text, o.config),
                               {o.out_dir, o.resume, o.quiet, o.threads, o.packing_only});
  }
  if (o.packing_only) throw InputError("--packing-only applies to sinkhole cases (a config with [sinkhole]) only");
  io::Scene scene = o.config.empty()
                        ? io::load_scene_text(io::default_scene_text(),
                                              "<embedded default job: experiments/default/trapdoor_small.toml>")
                        : io::load_scene_file(o.config);
  io::check_work(scene, o.large);  // before the output folder is claimed: nothing is written
  const fs::path out = o.out_dir.empty() ? fs::path(scene.output.directory) : fs::path(o.out_dir);
  const OutputDirectory claim(out, "checkpoint.h5", o.resume, o.force);
  SceneRun run(o, scene, out);
  run.run();
  run.print_summary();
  return 0;
}

}  // namespace demcal::engine
