// SPDX-License-Identifier: GPL-3.0-or-later
// Named, typed inputs of an experiment: each declared once with its name, unit, physical range and
// a line of meaning, and read, set and listed through this table only (DESIGN: one declaration
// per input). A value outside the physical range is refused where it enters (io/field_reader
// when a file is read; set() for a value computed at run time), naming the input, the value and
// the range, so that e.g. a negative rolling friction never reaches a simulation.
#pragma once
#include <cassert>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace demcal {

struct FieldInfo {
  std::string name;
  std::string unit;  // SI ("m", "Pa", "m/s", "s", "kg/m^3"; "-" for a pure number)
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;  // (lo, ...] or [..., hi)
  std::string meaning;

  bool contains(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  // e.g. "[0, 10]" or "(0, 0.5)", with the unit
  std::string range_text() const {
    std::ostringstream s;
    s << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    if (unit != "-") s << " " << unit;
    return s.str();
  }
  // The reason v is refused ("" when it is in range).
  std::string refusal(double v) const {
    if (contains(v)) return "";
    std::ostringstream s;
    s << "value " << v << " is outside the physical range " << range_text() << " of " << name;
    if (!meaning.empty()) s << " (" << meaning << ")";
    return s.str();
  }
};

using FieldSchema = std::vector<FieldInfo>;

// The refusal of an unknown input name: `unknown` is the table's phrase with {} for the name (e.g.
// "'{}' is not a lifting-cylinder input"), followed by the known names.
inline std::string unknown_field_message(const std::string& name, const std::string& unknown,
                                         const std::string& known) {
  const auto at = unknown.find("{}");
  const std::string phrase = at == std::string::npos ? unknown : unknown.substr(0, at) + name + unknown.substr(at + 2);
  return phrase + " (known: " + known + ")";
}

// Range shorthands for the tables: Positive(hi) = (0, hi], NonNegative(hi) = [0, hi],
// Fraction() = (0, 1].
struct Range {
  double lo, hi;
  bool lo_open, hi_open;
};
inline Range positive(double hi) { return {0, hi, true, false}; }
inline Range non_negative(double hi) { return {0, hi, false, false}; }
inline Range closed(double lo, double hi) { return {lo, hi, false, false}; }
inline Range half_open(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)

template <class Spec>
struct Field {
  FieldInfo info;
  double Spec::*member;
};

template <class Spec>
inline Field<Spec> field(const char* name, double Spec::*member, const char* unit, Range r, const char* meaning) {
  return {{name, unit, r.lo, r.hi, r.lo_open, r.hi_open, meaning}, member};
}

template <class Spec>
class FieldTable {
 public:
  // what: the experiment's name in messages; unknown: the phrase refusing an unknown name (see
  // unknown_field_message)
  FieldTable(std::string what, std::string unknown, std::vector<Field<Spec>> fields)
      : what_(std::move(what)), unknown_(std::move(unknown)), fields_(std::move(fields)) {}

  const std::string& what() const { return what_; }
  const std::string& unknown_phrase() const { return unknown_; }
  const std::vector<Field<Spec>>& fields() const { return fields_; }
  const Field<Spec>* find(const std::string& name) const {
    for (const auto& f : fields_)
      if (f.info.name == name) return &f;
    return nullptr;
  }
  // InputError naming the known inputs when `name` is not one.
  const Field<Spec>& at(const std::string& name) const {
    if (const Field<Spec>* f = find(name)) return *f;
    throw InputError(unknown_field_message(name, unknown_, names()));
  }
  // InputError for an unknown name or a value outside the physical range.
  void set(Spec& s, const std::string& name, double v) const {
    const Field<Spec>& f = at(name);
    const std::string why = f.info.refusal(v);
    if (!why.empty()) throw InputError(what_ + " input: " + why);
    s.*f.member = v;
  }
  // A search's candidate: a value inside the [[parameter]] bounds that were range-checked where the
  // study was read (io::read_parameter_tables), so not checked again. InputError for an unknown name.
  void assign_candidate(Spec& s, const std::string& name, double v) const {
    const Field<Spec>& f = at(name);
    assert(f.info.refusal(v).empty());
    s.*f.member = v;
  }
  double get(const Spec& s, const std::string& name) const { return s.*at(name).member; }
  FieldSchema schema() const {
    FieldSchema out;
    for (const auto& f : fields_) out.push_back(f.info);
    return out;
  }
  std::string names() const {
    std::string s;
    for (const auto& f : fields_) s += (s.empty() ? "" : ", ") + f.info.name;
    return s;
  }

 private:
  std::string what_, unknown_;
  std::vector<Field<Spec>> fields_;
};

}  // namespace demcal
