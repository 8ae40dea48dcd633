// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/field_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace demcal::io {

namespace {

std::string known_names(const FieldSchema& schema) {
  std::string s;
  for (const auto& f : schema) s += (s.empty() ? "" : ", ") + f.name;
  return s;
}

}  // namespace

const FieldInfo& field_named(Reader& r, const std::string& key, const std::string& name, const FieldSchema& schema,
                             const std::string& what) {
  for (const auto& f : schema)
    if (f.name == name) return f;
  r.fail(key, unknown_field_message(name, what, known_names(schema)));
}

double read_field_value(Reader& r, const std::string& key, const FieldInfo& f) {
  const double v = r.number(key);
  const std::string why = f.refusal(v);
  if (!why.empty()) r.fail(key, why);
  return v;
}

std::map<std::string, double> read_fields(Reader& r, const toml::table& t, const FieldSchema& schema) {
  std::map<std::string, double> out;
  for (const auto& f : schema)
    if (t.contains(f.name)) out[f.name] = read_field_value(r, f.name, f);
  return out;
}

std::map<std::string, double> read_set(Reader& r, const std::string& key, const FieldSchema& schema,
                                       const std::string& what) {
  std::map<std::string, double> out;
  const toml::table* t = r.table(key);
  if (!t) return out;
  Reader s(*t, r.where() + "." + key);
  for (const auto& [k, v] : *t) {
    const std::string name(k.str());
    out[name] = read_field_value(s, name, field_named(s, name, name, schema, what));
  }
  s.finish();
  return out;
}

std::vector<ParameterRow> read_parameter_tables(Reader& top, const toml::table& parent, const std::string& key,
                                                const std::string& where, const FieldSchema& schema,
                                                const std::string& what, ParameterTableKeys keys) {
  std::vector<ParameterRow> out;
  int k = 0;
  for (const toml::table* t : array_of_tables(top, parent, key)) {
    Reader r(*t, where + " #" + std::to_string(++k));
    ParameterRow p;
    p.name = r.string("name");
    const FieldInfo& f = field_named(r, "name", p.name, schema, what);
    for (const auto& q : out)
      if (q.name == p.name) r.fail("name", "parameter '" + p.name + "' is given twice");
    p.lo = read_field_value(r, "lo", f);
    p.hi = read_field_value(r, "hi", f);
    if (!(p.lo < p.hi)) r.fail("hi", "must be greater than lo (" + num(p.lo) + ")");
    if (keys.initial) p.initial = r.number("initial", 0.5 * (p.lo + p.hi), p.lo, p.hi);
    if (keys.log) {
      p.log = r.boolean("log", false);
      if (p.log && !(p.lo > 0)) r.fail("log", "a log-scaled parameter needs lo > 0");
    }
    if (keys.also && r.has("also"))
      for (const std::string& a : r.strings("also", 0)) {
        const FieldInfo& g = field_named(r, "also", a, schema, what);
        for (double v : {p.lo, p.hi})
          if (!g.contains(v)) r.fail("also", "'" + a + "' takes the values of " + p.name + ", but " + g.refusal(v));
        p.also.push_back(a);
      }
    r.finish();
    out.push_back(p);
  }
  return out;
}

PointList read_point_list(const std::string& path, const FieldSchema& schema, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the point list (" + std::strerror(errno) + ")");
  const auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream s(line);
    while (std::getline(s, cell, ',')) {
      const auto a = cell.find_first_not_of(" \t\r"), b = cell.find_last_not_of(" \t\r");
      cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    }
    if (!line.empty() && line.back() == ',') cells.push_back("");
    return cells;
  };
  PointList out;
  std::vector<const FieldInfo*> fields;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string at = path + ", line " + std::to_string(n);
    const std::vector<std::string> cells = split(line);
    if (out.names.empty()) {
      for (const std::string& name : cells) {
        const FieldInfo* f = nullptr;
        for (const FieldInfo& g : schema)
          if (g.name == name) f = &g;
        if (!f) {
          std::string known;
          for (const FieldInfo& g : schema) known += (known.empty() ? "" : ", ") + g.name;
          throw InputError(at + ": column '" + name + "': " + unknown_field_message(name, what, known));
        }
        if (std::find(out.names.begin(), out.names.end(), name) != out.names.end())
          throw InputError(at + ": column '" + name + "' is given twice");
        out.names.push_back(name), fields.push_back(f);
      }
      continue;
    }
    if (cells.size() != out.names.size())
      throw InputError(at + ": " + std::to_string(cells.size()) + " values for the " +
                       std::to_string(out.names.size()) + " columns of the header");
    std::vector<double> x;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      char* end = nullptr;
      const double v = std::strtod(cells[k].c_str(), &end);
      if (cells[k].empty() || end != cells[k].c_str() + cells[k].size())
        throw InputError(at + ", column " + out.names[k] + ": '" + cells[k] + "' is not a number");
      if (!fields[k]->contains(v)) throw InputError(at + ", column " + out.names[k] + ": " + fields[k]->refusal(v));
      x.push_back(v);
    }
    out.points.push_back(std::move(x));
    if (out.points.size() > kMaxStudyPoints)
      throw InputError(at + ": more than the " + std::to_string(kMaxStudyPoints) +
                       " points a study may evaluate; split the list");
  }
  if (out.names.empty() || out.points.empty())
    throw InputError(path + ": no points (expected a header line of input names, then one line per point)");
  return out;
}

}  // namespace demcal::io
