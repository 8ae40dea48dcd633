// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/case_outputs.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/csv_table.hpp"
#include "io/hdf5_file.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

double SinkholeOutputs::col(std::size_t r, const std::string& c) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == c) return rows[r][k];
  throw InputError(dir + "/series.csv: no column '" + c + "'");
}

double SinkholeOutputs::num(const std::string& k) const {
  const auto v = summary[k].value<double>();
  if (!v) throw InputError(dir + "/summary.toml: no number '" + k + "'");
  return *v;
}

double SinkholeOutputs::num_or_nan(const std::string& k) const { return summary[k].value_or(NAN); }

SinkholeOutputs load_sinkhole_outputs(const std::string& dir) {
  SinkholeOutputs c;
  c.dir = dir;
  const fs::path s = fs::path(dir) / "summary.toml", csv = fs::path(dir) / "series.csv";
  if (!fs::exists(s) || !fs::exists(csv))
    throw InputError(dir + ": expected summary.toml and series.csv written by `demcal run <case>`");
  try {
    c.summary = toml::parse_file(s.string());
  } catch (const toml::parse_error& e) {
    throw InputError(s.string() + ": " + std::string(e.description()));
  }
  c.name = c.summary["case"].value_or(fs::path(dir).filename().string());
  // the one CSV reader (io/csv_table): a torn or non-numeric row is an error naming file and line
  io::CsvTable t = io::read_csv_table(csv.string());
  c.columns = std::move(t.columns);
  c.rows = std::move(t.rows);
  if (c.rows.empty()) throw InputError(csv.string() + ": no rows");
  return c;
}

GridFrameData read_grid_frame(const std::string& dir, double t, const std::string& which) {
  if (which != "whole" && which != "front") throw InputError("grid '" + which + "': expected \"whole\" or \"front\"");
  const std::string path = (fs::path(dir) / "fields.h5").string();
  if (!fs::exists(path)) throw InputError(dir + ": no fields.h5 (written by `demcal run <case>`)");
  io::H5File f(path, io::H5File::Mode::Read);
  GridFrameData g;
  g.nx = f.attr_int64("grid", "nx"), g.nz = f.attr_int64("grid", "nz");
  g.x0 = f.attr_double("grid", "x0_m"), g.z0 = f.attr_double("grid", "z0_m");
  g.dx = f.attr_double("grid", "dx_m"), g.dz = f.attr_double("grid", "dz_m");
  const std::vector<double> times = f.read_doubles("frames/t_s");
  if (times.empty()) throw InputError(path + ": no frames");
  std::size_t best = 0;
  for (std::size_t k = 1; k < times.size(); ++k)
    if (std::fabs(times[k] - t) < std::fabs(times[best] - t)) best = k;
  g.t = times[best];
  const std::size_t n = static_cast<std::size_t>(g.nx * g.nz), at = best * n;
  const auto u = f.read_doubles("frames/" + which + "_u"), w = f.read_doubles("frames/" + which + "_w");
  const auto v = f.read_ints("frames/" + which + "_valid");
  if (w.size() < at + n || u.size() < at + n || v.size() < at + n)
    throw InputError(path + ": frames shorter than the grid");
  g.u.assign(u.begin() + static_cast<long>(at), u.begin() + static_cast<long>(at + n));
  g.w.assign(w.begin() + static_cast<long>(at), w.begin() + static_cast<long>(at + n));
  g.valid.assign(v.begin() + static_cast<long>(at), v.begin() + static_cast<long>(at + n));
  return g;
}

}  // namespace demcal::engine
