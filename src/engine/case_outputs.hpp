// SPDX-License-Identifier: GPL-3.0-or-later
// Reading back what `demcal run <sinkhole case>` wrote in its directory: summary.toml, series.csv
// and the displacement grids of fields.h5 (for the cross-case report and the scaling study).
#pragma once
#include <string>
#include <toml++/toml.h>
#include <vector>

namespace demcal::engine {

struct SinkholeOutputs {
  std::string name, dir;
  toml::table summary;
  std::vector<std::string> columns;  // of series.csv
  std::vector<std::vector<double>> rows;
  double col(std::size_t r, const std::string& c) const;  // InputError naming the file for a missing column
  double num(const std::string& k) const;                 // a number of summary.toml (InputError if absent)
  double num_or_nan(const std::string& k) const;          // ... NaN if absent
};
// InputError naming the directory if summary.toml or series.csv is missing or unreadable.
SinkholeOutputs load_sinkhole_outputs(const std::string& dir);

// One frame of a displacement grid of fields.h5 (the frame nearest to t).
struct GridFrameData {
  long nx = 0, nz = 0;
  double x0 = 0, z0 = 0, dx = 0, dz = 0;
  double t = 0;
  std::vector<double> u, w;  // nz x nx, row-major, j = 0 the lowest row (m)
  std::vector<int> valid;
  double x(long i) const { return x0 + static_cast<double>(i) * dx; }
  double z(long j) const { return z0 + static_cast<double>(j) * dz; }
};
// which = "whole" or "front".
GridFrameData read_grid_frame(const std::string& dir, double t, const std::string& which);

}  // namespace demcal::engine
