// SPDX-License-Identifier: GPL-3.0-or-later
// Checkpoint and restore of the complete World to HDF5: particles (all per-slot arrays, forces
// included), the neighbour list with every contact history, wall definitions with their histories
// and candidate lists, materials and interactions, settings, time, counters and the random
// generator. A restored Simulation continues bit for bit (same binary, same thread count).
// The file is written to `path.tmp` and renamed, so a crash never leaves a truncated checkpoint.
#pragma once
#include <map>
#include <string>

#include "sim/world.hpp"

namespace demcal::io {

struct CheckpointMeta {
  std::string config_text;                   // the run's configuration, verbatim
  std::map<std::string, std::string> extra;  // caller's progress markers (stage, ...)
};

void write_checkpoint(const std::string& path, const World& w, const CheckpointMeta& meta = {});
World read_checkpoint(const std::string& path, CheckpointMeta* meta = nullptr);

}  // namespace demcal::io
