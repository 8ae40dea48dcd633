// SPDX-License-Identifier: GPL-3.0-or-later
// An image sequence tracked with automatic reference updating (GeoPIV-RG's leapfrogging):
// frame k is correlated against the current reference image r (at first the first frame); when
// the lowest ZNCC among the valid subsets of frame k falls below `cc_min`, the reference becomes
// frame k - 1 and frame k is correlated again. The subsets then sit where the material points are
// in the new reference (at non-integer positions, sampled by the B-spline), so displacements stay
// Lagrangian: total(k) = total(r) + u(r -> k), at the material points' first-frame positions;
// the increments are total(k) - total(k - 1). A subset invalid in a reference frame is lost from
// then on (its position is no longer known) and flagged, never filled in.
#pragma once
#include <functional>
#include <vector>

#include "piv/correlate.hpp"

namespace demcal::piv {

struct SequenceSettings {
  PivSettings piv;
  double cc_min = 0.75;  // reference update threshold
};

struct TrackedPoint {
  double x0 = 0, y0 = 0;  // position in the first frame, px
  double u = 0, v = 0;    // total displacement since the first frame, px
  double du = 0, dv = 0;  // increment since the previous frame, px
  double zncc = 0;
  Flag flag = Flag::Unreached;
  bool lost = false;  // invalid in a reference frame: not tracked any more
  bool valid() const { return flag == Flag::Valid && !lost; }
};

struct FrameResult {
  int frame = 0;
  int reference = 0;  // index of the image used as reference for this frame
  bool reference_updated = false;
  SeedReport seeding;                // how this frame's correlation was seeded (none for frame 0)
  std::vector<TrackedPoint> points;  // the subsets of the first frame's grid, in its order
  int valid_count() const;
};

struct SequenceResult {
  PivField grid;                    // the first frame's grid (nx, ny, node map)
  std::vector<FrameResult> frames;  // frames[0] is the first frame (zero displacement)
};

// `image(k)` returns frame k (k < count); images are loaded when needed, two or three at a time.
SequenceResult track_sequence(int count, const std::function<Image(int)>& image, const SequenceSettings& s,
                              const std::function<void(const FrameResult&)>& progress = {});

}  // namespace demcal::piv
