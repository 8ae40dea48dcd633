// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/field_reader.hpp"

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

}  // namespace demcal::io
