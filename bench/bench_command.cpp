// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal bench`: particle-steps per second on the standard scene (bench/standard_scene.hpp).
// The settled packing is cached (as a checkpoint) so that repeated runs time the same state.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/report.hpp"
#include "bench/bench_command.hpp"
#include "bench/standard_scene.hpp"
#include "core/dispatch.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/checkpoint.hpp"
#include "sim/replicate.hpp"

namespace demcal::bench {

namespace {

long peak_rss_kib() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

// The state to time: --from's, else the cached settled standard scene (settled and cached once).
Simulation bench_state(const BenchOptions& o) {
  namespace fs = std::filesystem;
  fs::create_directories(o.cache_dir);
  char name[160];
  std::snprintf(name, sizeof name, "standard_%s_n%lld_seed%u_settle%g.h5", o.three_d ? "3d" : "slab", o.particles,
                o.seed, o.settle_time);
  const std::string cache = (fs::path(o.cache_dir) / name).string();
  if (!o.from.empty()) {
    Simulation sim(io::read_checkpoint(o.from));
    report::printf("state: %s (%zu particles at t = %.4g s)\n", o.from.c_str(), sim.world().particles.size(),
                   sim.world().time);
    return sim;
  }
  if (fs::exists(cache)) {
    try {
      Simulation sim(io::read_checkpoint(cache));
      report::printf("settled packing: %s (reused)\n", cache.c_str());
      return sim;
    } catch (const InputError& e) {
      report::printf("cached packing not usable (%s); making it again\n", e.what());
    }
  }
  Simulation sim = bench::make_standard_scene({o.particles, o.three_d, o.seed});
  if (o.threads > 0) sim.mutable_world().settings.threads = o.threads;
  report::printf("settling %lld spheres for %g s of simulated time (once; cached in %s)...\n", o.particles,
                 o.settle_time, cache.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  sim.run_for(o.settle_time);
  report::printf("  settled in %.1f s wall, kinetic energy %.3g J\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), sim.kinetic_energy());
  io::write_checkpoint(cache, sim.world());
  return sim;
}

// --open-holes, --lift, --replicate, --fresh-contacts, --skin.
void prepare_bench_state(const BenchOptions& o, Simulation& sim) {
  if (!o.lift_wall.empty()) {  // as export --lift starts it (engine/export_run.cpp)
    const WallId id = sim.wall_index(o.lift_wall);
    sim.move_wall(id, o.lift_speed * sim.world().walls[id.index].normal, sim.world().time, kNever);
    report::printf("wall '%s' moves along its axis at %g m/s from t = %.4g s\n", o.lift_wall.c_str(), o.lift_speed,
                   sim.world().time);
  }
  if (o.open_holes) {
    int opened = 0;
    for (std::size_t k = 0; k < sim.world().walls.size(); ++k)
      if (sim.world().walls[k].has_hole) sim.open_hole_at(WallId(static_cast<int>(k)), sim.world().time), ++opened;
    if (opened == 0)
      throw InputError("bench --open-holes: no wall of " +
                       (o.from.empty() ? std::string("the standard scene") : o.from) + " has a hole");
    report::printf("opened the holes of %d wall(s) at t = %.4g s\n", opened, sim.world().time);
  }
  if (o.replicate > 1) {
    sim = replicate_periodic(sim, o.replicate);  // sim/replicate.hpp
    report::printf("replicated %d times along the periodic axis: %zu particles\n", o.replicate,
                   sim.world().particles.size());
  }
  if (o.fresh_contacts) {  // as a LIGGGHTS run of an exported state starts (io/liggghts_export.hpp)
    World& w = sim.mutable_world();
    for (auto& h : w.pairs.history) h = ContactHistory{};
    for (auto& wh : w.wall_history)
      for (auto& h : wh) h = ContactHistory{};
    report::printf("contact histories cleared (tangential springs and rolling torques start at zero)\n");
  }
  if (o.skin > 0.0) {  // the lists are rebuilt with it before the first step
    report::printf("neighbour skin %.4g m (the state's: %.4g m)\n", o.skin, sim.world().skin);
    sim.set_skin(o.skin);
  }
}

// The memory a step must move at least (issue 29 item 3), in bytes: every array the step reads
// counted once, every array it writes once more, as if nothing stayed in cache from one step to
// the next; the passes' scratch lists (touching pairs, wall touches) are counted written and read.
// `pair_contacts` and `wall_contacts` are the step's touching pairs and wall contacts. Also gives
// the bytes those arrays hold (the step's working set).
struct StepTraffic {
  double bytes = 0, working_set = 0;
};
StepTraffic step_traffic(const World& w, double pair_contacts, double wall_contacts) {
  const double n = static_cast<double>(w.particles.size()), list = static_cast<double>(w.pairs.pairs());
  const double vec = sizeof(Vec3), hist = sizeof(ContactHistory);
  double candidates = 0;
  for (const auto& c : w.wall_candidates) candidates += static_cast<double>(c.size());
  const bool periodic = w.domain.any_periodic();
  // per particle: x, v, omega, force, torque read and written; radius, mass, inv_mass, inv_inertia,
  // material, x_ref (the rebuild test) read; the pair list's offsets read
  const double particle_read = n * (5 * vec + 4 * sizeof(double) + sizeof(int) + vec + sizeof(int));
  const double particle_written = n * 5 * vec;
  // per pair in the list: partner and (periodic) image shift read, touching flag read and written;
  // per touching pair: history read and written, its list entry and row written and read
  const double pair_read = list * (sizeof(int) + (periodic ? vec : 0) + 1) + pair_contacts * (hist + 2 * sizeof(int));
  const double pair_written = list * 1 + pair_contacts * (hist + 2 * sizeof(int));
  // per wall candidate: its slot read, its flag read and written, its touch (WallTouch) written and
  // read; per wall contact: its history read and written
  const double wall_read = candidates * (sizeof(int) + 1 + sizeof(WallTouch)) + wall_contacts * hist;
  const double wall_written = candidates * (1 + sizeof(WallTouch)) + wall_contacts * hist;
  StepTraffic t;
  t.bytes = particle_read + particle_written + pair_read + pair_written + wall_read + wall_written;
  t.working_set =
      particle_read + list * (sizeof(int) + 1 + hist + (periodic ? vec : 0)) + candidates * (sizeof(int) + 1 + hist);
  return t;
}

}  // namespace

int run_bench(const BenchOptions& o) {
  Simulation sim = bench_state(o);
  sim.mutable_world().settings.threads = o.threads;
  prepare_bench_state(o, sim);
  sim.step();  // warm up (and sets the thread count)
  const PhaseTimes before = sim.phase_times();
  const auto rebuilds0 = sim.world().rebuilds;
  const auto t0 = std::chrono::steady_clock::now();
  sim.run_steps(o.steps);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const PhaseTimes& after = sim.phase_times();
  const double nb = after.neighbour - before.neighbour, fo = after.force - before.force,
               in = after.integrate - before.integrate;
  const double n = after.particle_steps - before.particle_steps > 0
                       ? (after.particle_steps - before.particle_steps) / o.steps  // mean count (sinks remove some)
                       : static_cast<double>(sim.world().particles.size());
  const World& w = sim.world();
  if (o.from.empty())
    report::printf(
        "scene: %zu spheres 1.8-3.0 mm, %s, E = 3e8 Pa, e = 0.2, mu = 0.4, mu_r = 0.3 (EPSD2), dt = %.4g s (0.2 t_R)\n",
        w.particles.size(), o.three_d ? "3-D box" : "quasi-2D slab 300 x 7.5 mm", w.dt);
  else
    report::printf("scene: %s, %zu spheres after the timed steps, %zu walls, dt = %.4g s, periodic axes %d%d%d\n",
                   o.from.c_str(), w.particles.size(), w.walls.size(), w.dt, w.domain.periodic[0], w.domain.periodic[1],
                   w.domain.periodic[2]);
  report::printf("threads: %d, timed steps: %lld, wall %.3f s, kernels %s\n", sim.threads(), o.steps, wall,
                 kernel_isa().c_str());
  report::printf("particle_steps_per_second: %.4g\n", n * o.steps / wall);
  report::printf("time split: neighbour search %.1f %%, forces %.1f %%, integration %.1f %%, rest %.1f %%\n",
                 100 * nb / wall, 100 * fo / wall, 100 * in / wall, 100 * (wall - nb - fo - in) / wall);
  if (sim.threads() > 1) {  // the force pass's balance: each thread's own work and its wait at the barrier
    std::string work, wait;
    for (int t = 0; t < sim.threads(); ++t) {
      char b[64];
      std::snprintf(b, sizeof b, "%s%.3f", t ? " / " : "", after.thread_work[t] - before.thread_work[t]);
      work += b;
      std::snprintf(b, sizeof b, "%s%.3f", t ? " / " : "", after.thread_wait[t] - before.thread_wait[t]);
      wait += b;
    }
    report::printf("force pass per thread: work %s s, waiting at its barrier %s s\n", work.c_str(), wait.c_str());
  }
  report::printf("neighbour rebuilds: %lld in %lld steps; pairs in list per particle: %.2f\n",
                 static_cast<long long>(w.rebuilds - rebuilds0), o.steps, w.pairs.pairs() / n);
  const double pair_c = static_cast<double>(sim.pair_contact_count());
  const double wall_c = static_cast<double>(sim.contact_count()) - pair_c;
  report::printf("mean contacts per particle: %.3f (coordination: particle-particle %.3f + wall %.3f)\n",
                 (2.0 * pair_c + wall_c) / n, 2.0 * pair_c / n, wall_c / n);
  const StepTraffic traffic = step_traffic(w, pair_c, wall_c);
  report::printf(
      "memory moved per particle-step, at least: %.0f bytes (every array a step reads once, those it writes once "
      "more), %.2f GB/s at this rate; the step's arrays hold %.1f MiB\n",
      traffic.bytes / n, 1e-9 * traffic.bytes / n * (n * o.steps / wall), traffic.working_set / (1024.0 * 1024.0));
  // the bits of the state after the timed steps: the same on every clone of the kernels, every
  // thread count and every machine (tests/core/isa_clones.test.cpp)
  std::uint64_t h = kFnv1aBasis;
  for (const auto* v : {&w.particles.x, &w.particles.v, &w.particles.omega})
    h = fnv1a(v->data(), v->size() * sizeof(Vec3), h);
  report::printf("state hash (positions, velocities, spins): %016llx\n", static_cast<unsigned long long>(h));
  const long kib = peak_rss_kib();
  report::printf("peak memory per particle: %.0f bytes (peak RSS %.1f MiB, whole process)\n", kib * 1024.0 / n,
                 kib / 1024.0);
  return 0;
}

}  // namespace demcal::bench
