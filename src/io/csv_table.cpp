// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace demcal::io {

std::size_t CsvTable::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw InputError(path + ": no column '" + name + "'");
  return static_cast<std::size_t>(it - columns.begin());
}

bool CsvTable::has(const std::string& name) const {
  return std::find(columns.begin(), columns.end(), name) != columns.end();
}

namespace {

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) {
    const auto b = c.find_first_not_of(" \t\r"), e = c.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : c.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double number(const std::string& s) {
  if (s.empty()) return NAN;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() ? v : NAN;
}

}  // namespace

std::string exact(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

CsvTable read_csv_table(const std::string& path) {
  CsvTable t;
  t.path = path;
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read (missing, or no permission)");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    if (t.columns.empty()) {
      t.columns = cells(line);
      continue;
    }
    std::vector<std::string> c = cells(line);
    if (c.size() != t.columns.size())
      throw InputError(path + ", line " + std::to_string(n) + ": " + std::to_string(c.size()) +
                       " cells, the header has " + std::to_string(t.columns.size()) + " (a torn or edited file?)");
    std::vector<double> r;
    for (const auto& s : c) r.push_back(number(s));
    t.rows.push_back(std::move(r));
    t.text.push_back(std::move(c));
  }
  if (t.columns.empty()) throw InputError(path + ": empty (no header line)");
  return t;
}

}  // namespace demcal::io
