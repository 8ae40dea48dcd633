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
#include <sstream>

#include "app/commands.hpp"
#include "app/output_dir.hpp"
#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/scene_config.hpp"
#include "io/snapshot.hpp"
#include "io/toml_reader.hpp"
#include "experiments/sinkhole_trapdoor/sinkhole_case.hpp"

namespace demcal::app {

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
  std::ofstream(file, std::ios::binary | std::ios::trunc) << kept;
}

}  // namespace

int run_command(const RunOptions& o) {
  if (!o.config.empty()) {
    const std::string text = io::read_config_file(o.config);
    if (experiments::is_sinkhole_case(text))
      return experiments::run_sinkhole_case(experiments::load_sinkhole_case(text, o.config),
                                            {o.out_dir, o.resume, o.quiet, o.threads, o.packing_only});
  }
  if (o.packing_only) throw InputError("--packing-only applies to sinkhole cases (a config with [sinkhole]) only");
  io::Scene scene = o.config.empty()
                        ? io::load_scene_text(io::default_scene_text(),
                                              "<embedded default job: experiments/default/trapdoor_small.toml>")
                        : io::load_scene_file(o.config);
  const fs::path out = o.out_dir.empty() ? fs::path(scene.output.directory) : fs::path(o.out_dir);
  const OutputDirectory claim(out, "checkpoint.h5", o.resume, o.force);
  const std::string ckpt = (out / "checkpoint.h5").string();
  auto say = [&](const char* fmt, auto... args) {
    if (!o.quiet) {
      std::printf(fmt, args...);
      std::fflush(stdout);
    }
  };

  Simulation sim = std::move(scene.sim);
  std::size_t first_stage = 0;
  double stage_start = 0.0;
  if (o.resume) {
    io::CheckpointMeta meta;
    meta.extra = {{"stage", ""}, {"stage_start", ""}};
    World w = io::read_checkpoint(ckpt, &meta);
    if (meta.config_text != scene.text)
      throw InputError("--resume: the config differs from the one '" + ckpt +
                       "' was made with; resume with the same config or start a new run in another directory");
    sim = Simulation(std::move(w));
    first_stage = std::stoul(meta.extra["stage"]);
    stage_start = std::stod(meta.extra["stage_start"]);
    say("resuming '%s' at stage %zu of %zu, t = %.6g s, %zu particles\n", scene.source.c_str(), first_stage + 1,
        scene.stages.size(), sim.world().time, sim.world().particles.size());
  } else {
    std::ofstream(out / "config.toml") << scene.text;
    say("demcal run: %s\n", scene.source.c_str());
  }
  if (o.threads > 0) sim.mutable_world().settings.threads = o.threads;

  // A resumed run drops what was written after its checkpoint: it is about to produce it again.
  const double t_resume = sim.world().time;
  io::SnapshotWriter snaps((out / "snapshots").string(), scene.output.contacts, o.resume, t_resume);
  // Every row up to the checkpoint is on disk (the series is flushed before each checkpoint).
  if (o.resume) {
    keep_rows(out / "series.csv",
              [&](const std::string& row, std::size_t) {  // half a step: the printed time is rounded
                return std::stod(row.substr(0, row.find(','))) <= t_resume + 0.5 * sim.world().dt;
              });
    keep_rows(out / "stages.csv", [&](const std::string&, std::size_t k) { return k < first_stage; });
  }
  std::ofstream series(out / "series.csv", o.resume ? std::ios::app : std::ios::trunc);
  series.precision(10);
  if (!o.resume) series << "time_s,stage,particles,removed,removed_mass_kg,kinetic_energy_J,rms_speed_m_s,contacts\n";
  // stages.csv gets each stage's row the moment it ends (before the checkpoint that passes it)
  std::ofstream stages(out / "stages.csv", o.resume ? std::ios::app : std::ios::trunc);
  if (!o.resume) stages << "stage,action,end_time_s,particles,removed,wall_s\n" << std::flush;
  auto check_written = [&](std::ofstream& f, const char* name) {
    if (!f) throw OutputError("cannot write '" + (out / name).string() + "' (disk full or a file-size limit?)");
  };

  std::size_t stage = first_stage;
  auto t_wall0 = Clock::now(), t_last_print = Clock::now(), t_last_ckpt = Clock::now();
  std::int64_t steps_at_print = sim.world().step;
  double stage_end_estimate = 0.0;  // simulated time the current stage ends at (upper bound)
  auto checkpoint = [&](std::size_t stage_index, double start) {
    series.flush();  // the rows up to this state are on disk before the state that resumes after them
    check_written(series, "series.csv");
    char exact[64];
    std::snprintf(exact, sizeof exact, "%.17g", start);  // round-trips the double
    io::write_checkpoint(ckpt, sim.world(),
                         {scene.text, {{"stage", std::to_string(stage_index)}, {"stage_start", exact}}});
    t_last_ckpt = Clock::now();
  };
  bool observers_set = false;
  auto set_observers = [&]() {
    if (observers_set) return;
    observers_set = true;
    const double dt = sim.time_step();
    const int every_series = std::max(1, static_cast<int>(std::lround(1e-3 / dt)));
    sim.add_observer(every_series, [&](const World& w) {
      series << w.time << ',' << '"' << scene.stages[stage].name << '"' << ',' << w.particles.size() << ','
             << w.removed.size() << ',' << removed_mass(w) << ',' << sim.kinetic_energy() << ',' << rms_speed(w) << ','
             << sim.contact_count() << '\n';
    });
    if (scene.output.snapshot_interval > 0)
      sim.add_observer(std::max(1, static_cast<int>(std::lround(scene.output.snapshot_interval / dt))),
                       [&](const World& w) { snaps.write(w); });
    sim.add_observer(200, [&](const World& w) {
      const auto now = Clock::now();
      const double since = std::chrono::duration<double>(now - t_last_print).count();
      if (since >= 2.0 && !o.quiet) {
        const double rate = (w.step - steps_at_print) * static_cast<double>(w.particles.size()) / since;
        const double sim_rate = (w.step - steps_at_print) * w.dt / since;
        const double left = stage_end_estimate - w.time;
        std::printf(
            "  [%zu/%zu %s] t = %.4f s | %zu particles, %zu removed | rms speed %.2e m/s | %.2f M particle-steps/s | "
            "stage ETA %s%s\n",
            stage + 1, scene.stages.size(), scene.stages[stage].name.c_str(), w.time, w.particles.size(),
            w.removed.size(), rms_speed(w), rate / 1e6,
            scene.stages[stage].action == io::StageAction::Settle ? "<= " : "",
            seconds_text(left > 0 ? left / sim_rate : 0).c_str());
        std::fflush(stdout);
        t_last_print = now;
        steps_at_print = w.step;
      }
      if (std::chrono::duration<double>(now - t_last_ckpt).count() >= scene.output.checkpoint_interval)
        checkpoint(stage, stage_start);
    });
  };

  try {
    for (; stage < scene.stages.size(); ++stage) {
      const io::Stage& s = scene.stages[stage];
      World& w = sim.mutable_world();
      const bool fresh_stage = stage != first_stage || !o.resume;
      if (fresh_stage) stage_start = w.time;
      const auto t_stage = Clock::now();
      say("stage %zu/%zu '%s' (%s) at t = %.6g s\n", stage + 1, scene.stages.size(), s.name.c_str(),
          action_name(s.action), w.time);
      if (fresh_stage && s.name == scene.output.displacement_from) {
        for (std::size_t i = 0; i < w.particles.size(); ++i) w.particles.x_origin[i] = w.particles.x[i];
        say("  displacements count from here (t = %.6g s; [output] displacement_from)\n", w.time);
      }
      switch (s.action) {
        case io::StageAction::Insert: {
          const InsertReport r = insert_particles(sim, s.insert);
          say("  inserted %lld spheres (%.3g m^3 of solid), %zu in total\n", r.placed, r.solid_volume,
              sim.world().particles.size());
          break;
        }
        case io::StageAction::Settle: {
          set_observers();
          stage_end_estimate = stage_start + s.max_time;
          const double left = stage_start + s.max_time - w.time;
          const bool rest = sim.run_until(
              [&](const World& ww) { return ww.time - stage_start >= s.min_time && rms_speed(ww) < s.rest_velocity; },
              left, 100);
          if (rest)
            say("  at rest after %.4g s (rms speed %.3g m/s < %.3g)\n", sim.world().time - stage_start,
                rms_speed(sim.world()), s.rest_velocity);
          else
            say("  note: not at rest after max_time = %.4g s (rms speed %.3g m/s, asked < %.3g); continuing\n",
                s.max_time, rms_speed(sim.world()), s.rest_velocity);
          break;
        }
        case io::StageAction::Run: {
          set_observers();
          stage_end_estimate = stage_start + s.duration;
          sim.run_for(stage_start + s.duration - w.time);
          break;
        }
        case io::StageAction::OpenHole: {
          try {
            sim.open_hole_at(sim.wall_index(s.wall), w.time);
          } catch (const InputError& e) {
            throw InputError("stage '" + s.name + "': " + e.what());
          }
          say("  hole of '%s' open from t = %.6g s\n", s.wall.c_str(), w.time);
          break;
        }
        case io::StageAction::RemoveWall: {
          sim.remove_wall_at(sim.wall_index(s.wall), w.time);
          break;
        }
        case io::StageAction::MoveWall: {
          sim.move_wall(sim.wall_index(s.wall), s.velocity, w.time, w.time + s.duration);
          break;
        }
        case io::StageAction::DeleteAbove: {
          const double z = s.z;
          const std::size_t n = sim.remove_particles([z](const World& ww, int i) { return ww.particles.x[i].z > z; });
          say("  removed %zu particles above z = %.4g m, %zu left\n", n, z, sim.world().particles.size());
          break;
        }
      }
      const double wall_s = std::chrono::duration<double>(Clock::now() - t_stage).count();
      stages << '"' << s.name << "\"," << action_name(s.action) << ',' << sim.world().time << ','
             << sim.world().particles.size() << ',' << sim.world().removed.size() << ',' << wall_s << '\n'
             << std::flush;
      check_written(stages, "stages.csv");
      if (sim.world().particles.size() > 0) snaps.write(sim.world());  // replaces one at the same time
      checkpoint(stage + 1, sim.world().time);
    }
  } catch (const SimulationError& e) {
    // Keep the state that failed for inspection (ParaView), and say where it is; the last good
    // checkpoint is untouched, so --resume (after fixing the cause) restarts from it.
    series.flush();
    io::SnapshotWriter failed((out / "failed_state").string(), true);
    failed.write(sim.world());
    throw SimulationError(std::string(e.what()) + "\n  the failing state is in " + failed.xdmf_path() +
                              "; the last checkpoint " + ckpt + " is intact",
                          e.step());
  }
  const World& w = sim.world();
  const double total = std::chrono::duration<double>(Clock::now() - t_wall0).count();
  const PhaseTimes& pt = sim.phase_times();
  std::printf("done: t = %.6g s simulated in %s wall (%d threads), %lld steps of dt = %.4g s\n", w.time,
              seconds_text(total).c_str(), sim.threads(), static_cast<long long>(w.step), w.dt);
  std::size_t sunk = 0, left_domain = 0, deleted = 0;
  for (const auto& r : w.removed) (r.sink >= 0 ? sunk : r.sink == -1 ? left_domain : deleted)++;
  std::printf(
      "  particles: %zu in the box; removed %zu through sinks, %zu leaving the domain, %zu deleted by stages (%.4g kg "
      "in all)\n",
      w.particles.size(), sunk, left_domain, deleted, removed_mass(w));
  std::printf("  time split: neighbours %.1f s, forces %.1f s, integration %.1f s (stepping %.1f s in all)\n",
              pt.neighbour, pt.force, pt.integrate, pt.stepping);
  std::printf("  particle_steps: %.6g, particle_steps_per_second: %.4g (stepping time), %.4g (whole run)\n",
              pt.particle_steps, pt.particle_steps / pt.stepping, pt.particle_steps / total);
  std::printf("  output: %s (%d snapshots; open %s in ParaView), %s, %s, %s\n", snaps.h5_path().c_str(), snaps.count(),
              snaps.xdmf_path().c_str(), (out / "series.csv").c_str(), (out / "stages.csv").c_str(), ckpt.c_str());
  return 0;
}

}  // namespace demcal::app
