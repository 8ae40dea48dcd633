// SPDX-License-Identifier: GPL-3.0-or-later
// The config of `demcal piv <config>` (TOML). Paths follow demcal's one rule: a file or folder to
// read (images, masks) relative to the config file, the output directory relative to the working
// directory (as `[output] directory` of every study and scene):
//   [images]  files = ["f000.png", ...]  or  directory = "frames" + extension = ".png" (sorted by
//             name); frame_rate = 1.0 (frames per second, for the time column)
//   [scale]   m_per_px = 1e-4  or  points = [[x1, y1], [x2, y2]] + distance = 0.05 (m, between
//             them); origin = [x, y] (the pixel at physical x = z = 0; default: bottom-left pixel).
//             Optional: without it the work is in pixels (the CSV's metre columns are NaN, the
//             maps in px)
//   [roi]     rect = [x0, y0, x1, y1] or polygon = [[x, y], ...]; masks = [[[x, y], ...], ...]
//             (the wall faces, the gate); subset centres inside, pixels
//   [piv]     subset = 31, step = 16, seed = [x, y], search_radius = 16, cc_seed = 0.9,
//             cc_min = 0.75 (reference update), cc_valid = 0.6, shape_order = 1,
//             interpolation = 5, gauss_sigma = 0, max_iterations = 40, convergence = 1e-4
//   [output]  directory = "out/piv", png_every = 0 (0: pictures of the last frame only)
#pragma once
#include <string>
#include <vector>

#include "core/fields.hpp"
#include "piv/sequence.hpp"

namespace demcal::engine {

struct PivConfig {
  std::string source, text;
  std::vector<std::string> files;
  double frame_rate = 1.0;
  bool has_scale = false;  // [scale] given (else pixels only)
  double m_per_px = 0;     // 0: from points + distance
  std::vector<piv::Point2> scale_points;
  double scale_distance = 0;
  bool has_origin = false;
  piv::Point2 origin;
  piv::SequenceSettings sequence;
  std::string output_dir = "out/piv";
  int png_every = 0;
};

// The [piv] table's numbers, each declared once (name, unit, range, default, meaning): read by
// load_piv_text through this table and listed by `demcal inputs` (docs/inputs.md). Units are image
// pixels ("px"): not the metres of a sinkhole case's `subset` and `spacing`.
struct PivKey {
  FieldInfo info;
  double default_value;
  bool integer;
};
const std::vector<PivKey>& piv_keys();

PivConfig load_piv_config(const std::string& path);
PivConfig load_piv_text(const std::string& text, const std::string& source, const std::string& base_dir);

}  // namespace demcal::engine
