// SPDX-License-Identifier: GPL-3.0-or-later
// Subset image correlation in the manner of GeoPIV-RG (Stanier, Blaber, Take & White 2016):
//
// - Criterion: zero-normalised sum of squared differences, reported as ZNCC = 1 - ZNSSD / 2
//   (insensitive to offset and scale of the grey levels, e.g. a changed contrast).
// - Seed: an integer-pixel ZNCC search (OpenCV matchTemplate, TM_CCOEFF_NORMED) within
//   `search_radius` px of the initial guess at the seed subset, then sub-pixel refinement; the
//   seed must reach `cc_seed`, otherwise the frame fails with that message.
// - Reliability-guided propagation: a priority queue on ZNCC; each subset is started from the warp
//   of its best solved neighbour (u + du/dx dx + du/dy dy, ...), so no integer search is needed
//   away from the seed.
// - Sub-pixel: inverse-compositional Gauss-Newton (Baker & Matthews 2004; Pan et al. 2013) with a
//   first-order subset shape function (u, du/dx, du/dy, v, dv/dx, dv/dy), the reference subset's
//   gradients and Hessian precomputed once, the deformed image sampled by cubic B-spline
//   interpolation (piv/bspline.hpp), quintic by default, cubic on request. Stops when |dp| (displacement and gradient x
//   half subset) < `convergence` px or after `max_iterations`.
// - `shape_order` 0 fits the translation only (u, v): lower random error for rigid or nearly
//   uniform fields, where the gradients are not worth their noise.
// - Optional Gaussian pre-filter of both images (`gauss_sigma`; Pan 2013 shows it lowers the
//   noise-induced random error and interpolation bias at the cost of some spatial resolution).
// - Validity: a subset is valid when IC-GN converged, ZNCC >= `cc_valid` and it stayed inside the
//   image; others are flagged (valid = false, with the reason), never filled in.
// Subset centres are the grid nodes x0 + i step, y0 + j step inside the region of interest
// (rectangle or polygon, minus mask polygons) with the whole subset inside the image, the first
// node placed so that subsets cover whole pixels (centres at integers for odd subset sizes, at
// half pixels for even ones); a subset
// may be centred at a non-integer position (after a reference update, see sequence.hpp).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "piv/bspline.hpp"
#include "piv/image.hpp"

namespace demcal::piv {

struct Point2 {
  double x = 0, y = 0;
};

struct Roi {
  // Rectangle [x0, x1] x [y0, y1] in pixels; all zero = the whole image.
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::vector<Point2> polygon;             // if given, replaces the rectangle
  std::vector<std::vector<Point2>> masks;  // subsets whose centre falls inside one are left out
};

struct PivSettings {
  int subset = 31;  // px, odd or even (square)
  int step = 16;    // px between subset centres
  Roi roi;
  std::optional<Point2> seed;  // the seed subset's position (default: the node nearest the ROI centre)
  int search_radius = 16;      // px, integer search at the seed
  double cc_seed = 0.9;        // the seed must correlate at least this well
  double cc_valid = 0.6;       // below this a subset is flagged invalid
  int max_iterations = 40;
  double convergence = 1e-4;  // px
  double gauss_sigma = 0.0;   // px; > 0: both images low-passed first (lowers noise-induced error)
  int shape_order = 1;        // 1: first-order subset shape function; 0: translation only
  int interpolation = 5;      // B-spline degree: 5 (quintic) or 3 (cubic)
};

enum class Flag { Valid = 0, LowCorrelation, NotConverged, OutsideImage, Unreached };
const char* flag_name(Flag f);

struct Subset {
  double x = 0, y = 0;                    // centre in the reference image, px
  double u = 0, v = 0;                    // displacement, px
  double ux = 0, uy = 0, vx = 0, vy = 0;  // displacement gradients of the shape function
  double zncc = 0;
  int iterations = 0;
  Flag flag = Flag::Unreached;
  bool valid() const { return flag == Flag::Valid; }
};

// How a correlation was seeded, for the log (issue 30 item 9): the subset that seeded it, where
// that is against the seed asked for (a `seed` between nodes, or off the region, goes to the
// nearest node of the grid), what the integer search found there, and how many islands (subsets
// the propagation did not reach) took seeds of their own.
struct SeedReport {
  int subset = -1;                                // index into subsets; -1: not seeded yet
  double x = 0, y = 0;                            // its position, px
  bool given = false;                             // a `seed` was given ...
  double given_x = 0, given_y = 0, moved_px = 0;  // ... there, and the node is this far from it
  int tries = 0;                     // nodes tried before one took (without a given seed: nearest the centre first)
  bool searched = false;             // the integer search ran and found ...
  int search_du = 0, search_dv = 0;  // ... this whole-pixel displacement
  double zncc = 0;                   // the seed's ZNCC after IC-GN
  int extra_seeds = 0;               // islands seeded
};

struct PivField {
  int nx = 0, ny = 0;                         // grid of nodes (row-major; nodes outside the ROI are absent)
  double x_first = 0, y_first = 0, step = 1;  // node (i, j) is at (x_first + i step, y_first + j step)
  std::vector<Subset> subsets;                // one per node inside the ROI
  std::vector<int> node;                      // nx * ny: index into subsets or -1
  SeedReport seeding;                         // how correlate() seeded it
  int valid_count() const;
};
// One line for the log, e.g. "seed (150, 90) px (the node nearest the given (152, 91), 2.2 px
// away), integer search (+3, -1) px, ZNCC 0.993; 2 extra seeds for islands".
std::string seed_text(const SeedReport& r);

// The grid of subset centres for an image of the given size.
PivField make_grid(int width, int height, const PivSettings& s);

// Correlates `ref` with `def` at the subsets of `grid` (their x, y; u, v etc. are the initial
// guess at the seed when `use_guess`). InputError for bad settings; a seed that fails throws
// InputError naming its position and ZNCC.
PivField correlate(const Image& ref, const Image& def, PivField grid, const PivSettings& s, bool use_guess = false);

// The same with prebuilt interpolants (for sequences that reuse an image).
PivField correlate(const Image& ref, const BSplineImage& ref_spline, const Image& def, const BSplineImage& def_spline,
                   PivField grid, const PivSettings& s, bool use_guess = false);

}  // namespace demcal::piv
