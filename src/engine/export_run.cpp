// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal export`: write a saved World (checkpoint or packing) in another code's format. For now
// LIGGGHTS 3.8 (io/liggghts_export.hpp), so that it can be run side by side on the same state.
#include <cstdio>

#include "engine/report.hpp"
#include "engine/runner.hpp"
#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/liggghts_export.hpp"
#include "sim/simulation.hpp"

namespace demcal::engine {

int run_export(const ExportOptions& o) {
  Simulation sim(io::read_checkpoint(o.state));
  if (!o.lift_wall.empty()) {  // as bench --lift starts it (bench/bench_command.cpp)
    const WallId id = sim.wall_index(o.lift_wall);
    sim.move_wall(id, o.lift_speed * sim.world().walls[id.index].normal, sim.world().time, kNever);
    report::printf("wall '%s' moves along its axis at %g m/s from t = %.4g s\n", o.lift_wall.c_str(), o.lift_speed,
                   sim.world().time);
  }
  const World& w = sim.world();
  io::LiggghtsExportOptions lo;
  lo.directory = o.liggghts_dir;
  lo.open_holes = o.open_holes;
  lo.skin = o.skin;
  lo.steps = o.steps;
  lo.chunk = o.chunk;
  lo.replicate = o.replicate;
  lo.source = o.state;
  const io::LiggghtsExportSummary s = io::export_liggghts(w, lo);
  report::printf(
      "wrote %s/in.demcal and data.demcal: %zu atoms of %d types, %d primitive wall(s), %d mesh(es) of %d triangles; "
      "%lld steps of %.4g s\n",
      o.liggghts_dir.c_str(), s.atoms, s.atom_types, s.primitive_walls, s.meshes, s.triangles, o.steps, w.dt);
  if (s.left_out > 0) report::printf("left out %zu particle(s) already past a sink face\n", s.left_out);
  return 0;
}

}  // namespace demcal::engine
