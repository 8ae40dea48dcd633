// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/piv_import.hpp"

#include <matio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "io/hdf5_file.hpp"

namespace demcal::io {

namespace {

struct Columns {
  std::vector<double> x, y, u, v, valid, zncc;
};

std::string lower_ext(const std::string& p) {
  std::string e = std::filesystem::path(p).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e;
}

std::string trimmed(std::string c) {
  c.erase(0, c.find_first_not_of(" \t\r"));
  c.erase(c.find_last_not_of(" \t\r") + 1);
  return c;
}

// One cell: a number in full, or empty / NaN for a missing subset. Anything else is an error naming
// the file, line and column: a unit in a cell ("-1.0mm" read as -1.0 m), text in a numeric column
// (read as missing) and a decimal comma (a row longer than its header) were taken silently before.
double csv_number(const std::string& path, int row, const std::string& column, const std::string& cell) {
  const std::string c = trimmed(cell);
  if (c.empty() || c == "nan" || c == "NaN" || c == "NAN") return NAN;
  char* end = nullptr;
  const double v = std::strtod(c.c_str(), &end);
  if (end == c.c_str() + c.size() && std::isfinite(v)) return v;
  throw InputError("PIV import '" + path + "', line " + std::to_string(row) + ", column '" + column + "': '" + c +
                   "' is not a number (give numbers only, in the units of [import] units; an empty cell or NaN "
                   "marks a missing subset)");
}

Columns read_csv(const PivImportSpec& s) {
  std::ifstream in(s.path);
  if (!in) throw InputError("PIV import '" + s.path + "': cannot open it");
  std::string line;
  std::vector<std::string> header;
  int row = 0;
  while (std::getline(in, line)) {
    ++row;
    if (row == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) header.push_back(trimmed(c));
    break;
  }
  auto col = [&](const std::string& name, bool required) -> int {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return static_cast<int>(k);
    if (required) throw InputError("PIV import '" + s.path + "': no column '" + name + "' in the header");
    return -1;
  };
  const int cx = col(s.x, true), cy = col(s.y, true), cu = col(s.u, true), cv = col(s.v, true);
  const int cval = s.valid.empty() ? -1 : col(s.valid, true);
  const int czncc = s.zncc.empty() ? -1 : col(s.zncc, true);
  Columns out;
  while (std::getline(in, line)) {
    ++row;
    if (trimmed(line).empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (cells.size() != header.size())
      throw InputError(
          "PIV import '" + s.path + "', line " + std::to_string(row) + ": " + std::to_string(cells.size()) +
          " values, the header has " + std::to_string(header.size()) +
          (cells.size() > header.size() ? " (a decimal comma? the separator is ',', the decimal mark '.')" : ""));
    const auto at = [&](int k) { return csv_number(s.path, row, header[k], cells[k]); };
    out.x.push_back(at(cx)), out.y.push_back(at(cy)), out.u.push_back(at(cu)), out.v.push_back(at(cv));
    if (cval >= 0) out.valid.push_back(at(cval));
    if (czncc >= 0) out.zncc.push_back(at(czncc));
  }
  return out;
}

Columns read_h5(const PivImportSpec& s) {
  H5File f(s.path, H5File::Mode::Read);
  Columns out;
  for (auto [name, dst] : {std::pair{s.x, &out.x}, {s.y, &out.y}, {s.u, &out.u}, {s.v, &out.v}}) {
    if (!f.exists("/" + name)) throw InputError("PIV import '" + s.path + "': no dataset '/" + name + "'");
    *dst = f.read_doubles("/" + name);
  }
  if (!s.valid.empty()) out.valid = f.read_doubles("/" + s.valid);
  if (!s.zncc.empty()) {
    if (!f.exists("/" + s.zncc)) throw InputError("PIV import '" + s.path + "': no dataset '/" + s.zncc + "'");
    out.zncc = f.read_doubles("/" + s.zncc);
  }
  return out;
}

std::vector<double> mat_var(mat_t* m, const PivImportSpec& s, const std::string& name) {
  matvar_t* v = Mat_VarRead(m, name.c_str());
  if (!v) throw InputError("PIV import '" + s.path + "': no variable '" + name + "'");
  std::vector<double> out;
  if (v->isComplex || v->data_type != MAT_T_DOUBLE || v->class_type != MAT_C_DOUBLE) {
    Mat_VarFree(v);
    throw InputError("PIV import '" + s.path + "': variable '" + name + "' is not a real double array");
  }
  std::size_t n = 1;
  for (int k = 0; k < v->rank; ++k) n *= v->dims[k];
  const double* d = static_cast<const double*>(v->data);
  out.assign(d, d + n);  // column-major: the order is the same for every variable, which is all we need
  Mat_VarFree(v);
  return out;
}

Columns read_mat(const PivImportSpec& s) {
  mat_t* m = Mat_Open(s.path.c_str(), MAT_ACC_RDONLY);
  if (!m) throw InputError("PIV import '" + s.path + "': not a MATLAB .mat file matio can read (v4, v5, v7.3)");
  Columns out;
  try {
    out.x = mat_var(m, s, s.x), out.y = mat_var(m, s, s.y), out.u = mat_var(m, s, s.u), out.v = mat_var(m, s, s.v);
    if (!s.valid.empty()) out.valid = mat_var(m, s, s.valid);
    if (!s.zncc.empty()) out.zncc = mat_var(m, s, s.zncc);
  } catch (...) {
    Mat_Close(m);
    throw;
  }
  Mat_Close(m);
  return out;
}

// Distinct values of a coordinate, which must be equally spaced.
std::vector<double> axis(const std::vector<double>& c, const std::string& what, const std::string& path) {
  std::vector<double> v;
  for (double x : c)
    if (std::isfinite(x)) v.push_back(x);
  std::sort(v.begin(), v.end());
  std::vector<double> d;
  const double span = v.empty() ? 0 : v.back() - v.front();
  for (double x : v)
    if (d.empty() || x - d.back() > 1e-6 * std::max(1.0, span)) d.push_back(x);
  for (std::size_t k = 2; k < d.size(); ++k)
    if (std::fabs((d[k] - d[k - 1]) - (d[1] - d[0])) > 1e-3 * (d[1] - d[0]))
      throw InputError("PIV import '" + path + "': the " + what + " values are not equally spaced (" +
                       std::to_string(d[k - 1]) + " to " + std::to_string(d[k]) + " after a spacing of " +
                       std::to_string(d[1] - d[0]) + ")");
  return d;
}

}  // namespace

measure::DisplacementGrid import_piv_field(const PivImportSpec& s) {
  if (!std::filesystem::exists(s.path))
    throw InputError("PIV import '" + s.path +
                     "': no such file: it does not exist (a measured field is a PIV output, demcal piv <config>; a "
                     "study's header names the command that makes its measured files)");
  double to_m;
  if (s.units == "px")
    to_m = s.m_per_px;
  else if (s.units == "mm")
    to_m = 1e-3;
  else if (s.units == "m")
    to_m = 1.0;
  else
    throw InputError("PIV import '" + s.path + "': units '" + s.units + "' (expected px, mm or m)");
  if (!(to_m > 0)) throw InputError("PIV import '" + s.path + "': m_per_px must be > 0");
  const std::string e = lower_ext(s.path);
  Columns c;
  if (e == ".csv" || e == ".txt")
    c = read_csv(s);
  else if (e == ".h5" || e == ".hdf5")
    c = read_h5(s);
  else if (e == ".mat")
    c = read_mat(s);
  else
    throw InputError("PIV import '" + s.path + "': unknown format '" + e + "' (expected .csv, .h5 or .mat)");
  const std::size_t n = c.x.size();
  if (n == 0 || c.y.size() != n || c.u.size() != n || c.v.size() != n || (!c.valid.empty() && c.valid.size() != n) ||
      (!s.zncc.empty() && c.zncc.size() != n))
    throw InputError("PIV import '" + s.path + "': x, y, u, v (and valid, zncc) must have the same, non-zero size");
  const std::vector<double> xs = axis(c.x, s.x, s.path), ys = axis(c.y, s.y, s.path);
  if (xs.size() < 1 || ys.size() < 1) throw InputError("PIV import '" + s.path + "': no finite coordinates");
  // A PIV field fills most of its grid (masks leave holes); points that fill under 1/16 of the
  // grid their coordinates span (e.g. on a diagonal: n points, an n x n grid) are not a field.
  if (static_cast<double>(xs.size()) * static_cast<double>(ys.size()) > 16.0 * static_cast<double>(n))
    throw InputError("PIV import '" + s.path + "': the " + std::to_string(n) +
                     " points do not lie on a regular grid (" + std::to_string(xs.size()) + " distinct " + s.x +
                     " values x " + std::to_string(ys.size()) + " distinct " + s.y + " values)");
  const double dx = xs.size() > 1 ? xs[1] - xs[0] : 1.0, dy = ys.size() > 1 ? ys[1] - ys[0] : 1.0;
  const double sy = s.y_down ? -1.0 : 1.0;  // physical z = sy * (y - origin_y)
  // z grows with j: for y down, the lowest row is the largest y
  const double z_lowest = sy > 0 ? (ys.front() - s.origin_y) * to_m : (s.origin_y - ys.back()) * to_m;
  measure::DisplacementGrid g =
      measure::make_displacement_grid((xs.front() - s.origin_x) * to_m, z_lowest, dx * to_m, dy * to_m,
                                      static_cast<int>(xs.size()), static_cast<int>(ys.size()));
  if (!s.zncc.empty()) g.zncc.assign(g.u.size(), NAN);
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(c.x[k]) || !std::isfinite(c.y[k])) continue;
    const int i = static_cast<int>(std::lround((c.x[k] - xs.front()) / dx));
    int j = static_cast<int>(std::lround((c.y[k] - ys.front()) / dy));
    if (sy < 0) j = static_cast<int>(ys.size()) - 1 - j;
    const std::size_t idx = g.index(i, j);
    const bool ok = std::isfinite(c.u[k]) && std::isfinite(c.v[k]) && (c.valid.empty() || c.valid[k] != 0);
    g.valid[idx] = ok;
    g.u[idx] = ok ? c.u[k] * to_m : 0.0;
    g.w[idx] = ok ? sy * c.v[k] * to_m : 0.0;
    if (!g.zncc.empty()) g.zncc[idx] = c.zncc[k];
  }
  g.source = s.path;
  return g;
}

}  // namespace demcal::io
