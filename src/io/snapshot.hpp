// SPDX-License-Identifier: GPL-3.0-or-later
// Particle snapshots for ParaView: one HDF5 file with a group per snapshot (position, radius,
// velocity, angular velocity, displacement since insertion, id, material; optionally the contact
// list with normal forces) and an XDMF index rewritten after every snapshot, so that a run that
// stops early still opens. Open the .xdmf in ParaView (reader "XDMF Reader"), show as Point
// Gaussian with the radius array as scale, or apply a Glyph filter (sphere, scale by radius, factor 2).
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "sim/world.hpp"

namespace demcal::io {

class SnapshotWriter {
 public:
  // `stem` without extension: writes stem.h5 and stem.xdmf. With `append`, an existing stem.h5 is
  // kept and new snapshots follow the ones in it up to time `keep_until` (a resumed run drops the
  // snapshots written after its checkpoint, which it is about to write again).
  explicit SnapshotWriter(std::string stem, bool with_contacts = false, bool append = false,
                          double keep_until = std::numeric_limits<double>::infinity());
  void write(const World& w);  // a state at the last snapshot's time replaces that snapshot
  int count() const { return static_cast<int>(entries_.size()); }
  std::string h5_path() const { return stem_ + ".h5"; }
  std::string xdmf_path() const { return stem_ + ".xdmf"; }

 private:
  void write_xdmf() const;
  struct Entry {
    std::string group;
    double time;
    std::size_t particles;
    std::size_t contacts;
  };
  std::string stem_;
  bool contacts_;
  std::vector<Entry> entries_;
};

}  // namespace demcal::io
