// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal bench`: particle-steps per second of the standard scene (bench/standard_scene.hpp) or of
// a saved state, on the threads asked for.
#pragma once
#include <string>

namespace demcal::bench {

struct BenchOptions {
  long long particles = 20000;
  long long steps = 2000;
  int threads = 0;
  bool three_d = false;
  std::string cache_dir = "out/bench-cache";
  double settle_time = 0.25;
  unsigned seed = 7;
  std::string from;             // time the steps of this checkpoint (a World, e.g. a sinkhole packing.h5)
  bool open_holes = false;      // open every wall's hole first (the trapdoor's gate: time its drainage)
  bool fresh_contacts = false;  // zero every contact history first (as a LIGGGHTS run of an export starts)
  int replicate = 1;            // copies along the periodic axis (the scene of `export --replicate N`)
  std::string lift_wall;        // move this wall along its axis (or normal) from the state's time on
  double lift_speed = 0.008;    // m/s (the lifting cylinder's lift: --lift cylinder)
  double skin = 0.0;            // m; > 0: the neighbour skin instead of the state's own (LIGGGHTS's, to compare)
};
int run_bench(const BenchOptions& o);

}  // namespace demcal::bench
