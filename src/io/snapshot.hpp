// SPDX-License-Identifier: GPL-3.0-or-later
// Snapshots for ParaView: one HDF5 file with a group per snapshot (position, radius, velocity,
// angular velocity, displacement since the reference time (Particles::x_origin: insertion, or
// the stage a scene names, e.g. the gate opening), id, material; the walls as surfaces; optionally
// the contact list and the force chains) and XDMF indexes rewritten after every snapshot, so that
// a run that stops early still opens: stem.xdmf (the particles), stem_walls.xdmf (walls at their
// position, a plate without its hole once open) and, with contacts, stem_chains.xdmf (a line per
// particle-particle contact with its normal force; io/paraview.hpp). Every snapshot has its own
// time value. In ParaView open them with the "XDMF Reader"; show the particles as Point Gaussian
// with the radius array as scale, or apply a Glyph filter (sphere, scale by radius, factor 2).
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
  std::string walls_xdmf_path() const { return stem_ + "_walls.xdmf"; }
  std::string chains_xdmf_path() const { return stem_ + "_chains.xdmf"; }

 private:
  void write_xdmf() const;
  struct Entry {
    std::string group;
    double time;
    std::size_t particles;
    std::size_t contacts;
    std::size_t wall_points = 0, wall_triangles = 0, chains = 0;
    bool vertices = true;  // the group holds /vertices (0..n-1), the particles' cells; older files do not
  };
  std::string stem_;
  bool contacts_;
  std::vector<Entry> entries_;
};

}  // namespace demcal::io
