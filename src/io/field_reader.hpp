// SPDX-License-Identifier: GPL-3.0-or-later
// The one reader of experiment inputs and bounded-parameter tables (every [test] / [sinkhole]
// table, every [[parameter]], [[sensitivity.parameter]], [[packing.parameter]],
// [[calibrate.parameter]] and [[sweep.axis]] table, every `set = { ... }`), over the field table
// an experiment declares (core/fields.hpp). A name that is not an input, or a value, bound or
// initial value outside the input's physical range, is refused here, when the file is read,
// naming the file, table, key, value and range.
#pragma once
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "core/fields.hpp"
#include "io/toml_reader.hpp"

namespace demcal::io {

// The field `name` of the schema; fails at r's `key` with the table's phrase for an unknown name
// (`what`, see core/fields.hpp unknown_field_message) and the known inputs.
const FieldInfo& field_named(Reader& r, const std::string& key, const std::string& name, const FieldSchema& schema,
                             const std::string& what);

// r.number(key) checked against the field's physical range.
double read_field_value(Reader& r, const std::string& key, const FieldInfo& f);

// Every key of r's table that names a field of the schema (others are left for the caller, whose
// finish() reports them): name -> value, range-checked.
std::map<std::string, double> read_fields(Reader& r, const toml::table& t, const FieldSchema& schema);

// `key = { name = value, ... }` of r (e.g. a stage's or a sweep's `set`), every name a field.
std::map<std::string, double> read_set(Reader& r, const std::string& key, const FieldSchema& schema,
                                       const std::string& what);

struct ParameterRow {
  std::string name;
  double lo = 0, hi = 1;
  double initial = NAN;  // NaN where the table may not give it, or did not
  bool log = false;
  std::vector<std::string> also;  // other inputs set to the same value (packing fit)
};

struct ParameterTableKeys {
  bool initial = true;  // `initial` allowed (default: the middle of lo and hi)
  bool log = false;     // `log = true` allowed (a geometric scale; needs lo > 0)
  bool also = false;    // `also = [names]` allowed
};

// Every [[key]] table of `parent` (read through `top`): name (a field, given once), lo < hi, both
// within the field's physical range, initial in [lo, hi]; `where` names the tables in messages
// (e.g. "case.toml, [[packing.parameter]]").
std::vector<ParameterRow> read_parameter_tables(Reader& top, const toml::table& parent, const std::string& key,
                                                const std::string& where, const FieldSchema& schema,
                                                const std::string& what, ParameterTableKeys keys = {});

// The most points a study may evaluate (a sweep's grid or list, a sensitivity design): above it a
// study runs for months (docs/inputs.md, "Limits").
inline constexpr std::size_t kMaxStudyPoints = 1'000'000;

// A list of points (`points = "points.csv"` of a sweep): a CSV file whose first line not starting
// with '#' names the inputs (each a field of the schema, once), then one line per point with one
// number per input, each within the field's physical range. InputError names the file, line,
// column and value; an empty list is refused.
struct PointList {
  std::vector<std::string> names;
  std::vector<std::vector<double>> points;
};
PointList read_point_list(const std::string& path, const FieldSchema& schema, const std::string& what);

}  // namespace demcal::io
