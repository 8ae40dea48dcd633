// SPDX-License-Identifier: GPL-3.0-or-later
// Reading TOML tables with precise errors (file, table, key, value, what was expected), shared by
// the scene and the study configs. Every key read is remembered, so that finish() reports any other.
#pragma once
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>
#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/vec3.hpp"

namespace demcal::io {

inline std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Reads one TOML table, remembering which keys were asked for so that any other key is reported.
class Reader {
 public:
  Reader(const toml::table& t, std::string where) : t_(t), where_(std::move(where)) {}

  bool has(const std::string& k) {
    used_.insert(k);
    return t_.contains(k);
  }
  [[noreturn]] void fail(const std::string& k, const std::string& msg) const {
    throw InputError(where_ + ", key '" + k + "': " + msg);
  }
  double number(const std::string& k, std::optional<double> def = {}, double lo = -INFINITY, double hi = INFINITY) {
    used_.insert(k);
    const toml::node* n = t_.get(k);
    if (!n) {
      if (!def) fail(k, "missing (expected a number)");
      return *def;
    }
    auto v = n->value<double>();
    if (!v || !(n->is_floating_point() || n->is_integer())) fail(k, "expected a number");
    // inf and nan are never physical inputs (a stage of infinite duration ran 0 s; a NaN wall
    // point removed the floor): refused here, once, for every number of every table
    if (!std::isfinite(*v)) fail(k, "value " + num(*v) + " is not a finite number");
    if (!(*v >= lo && *v <= hi)) fail(k, "value " + num(*v) + " is out of range [" + num(lo) + ", " + num(hi) + "]");
    return *v;
  }
  long long integer(const std::string& k, long long def, long long lo, long long hi) {
    used_.insert(k);
    const toml::node* n = t_.get(k);
    if (!n) return def;
    auto v = n->value<long long>();
    if (!v || !n->is_integer()) fail(k, "expected an integer");
    if (*v < lo || *v > hi)
      fail(k,
           "value " + std::to_string(*v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return *v;
  }
  bool boolean(const std::string& k, bool def) {
    used_.insert(k);
    const toml::node* n = t_.get(k);
    if (!n) return def;
    auto v = n->value<bool>();
    if (!v || !n->is_boolean()) fail(k, "expected true or false");
    return *v;
  }
  std::string string(const std::string& k, std::optional<std::string> def = {}) {
    used_.insert(k);
    const toml::node* n = t_.get(k);
    if (!n) {
      if (!def) fail(k, "missing (expected a string)");
      return *def;
    }
    auto v = n->value<std::string>();
    if (!v || !n->is_string()) fail(k, "expected a string");
    return *v;
  }
  std::vector<double> numbers(const std::string& k, std::size_t want = 0) {
    used_.insert(k);
    const toml::array* a = t_.get_as<toml::array>(k);
    const std::string expected = want ? "an array of " + std::to_string(want) + " numbers" : "an array of numbers";
    if (!a) fail(k, t_.contains(k) ? "expected " + expected : "missing (expected " + expected + ")");
    std::vector<double> out;
    for (const auto& e : *a) {
      auto v = e.value<double>();
      if (!v || !(e.is_floating_point() || e.is_integer())) fail(k, "every element must be a number");
      if (!std::isfinite(*v))
        fail(k, "element " + std::to_string(out.size() + 1) + " (" + num(*v) + ") is not a finite number");
      out.push_back(*v);
    }
    if (want && out.size() != want)
      fail(k, "expected " + std::to_string(want) + " numbers, got " + std::to_string(out.size()));
    return out;
  }
  Vec3 vec3(const std::string& k, std::optional<Vec3> def = {}) {
    if (!has(k)) {
      if (!def) fail(k, "missing (expected [x, y, z])");
      return *def;
    }
    auto v = numbers(k, 3);
    return {v[0], v[1], v[2]};
  }
  // Integers in [lo, hi] (not floats that happen to be whole: 1e30 is not a seed).
  std::vector<long long> integers(const std::string& k, long long lo, long long hi) {
    used_.insert(k);
    const toml::array* a = t_.get_as<toml::array>(k);
    if (!a) fail(k, t_.contains(k) ? "expected an array of integers" : "missing (expected an array of integers)");
    std::vector<long long> out;
    for (const auto& e : *a) {
      if (!e.is_integer()) fail(k, "every element must be an integer");
      const long long v = *e.value<long long>();
      if (v < lo || v > hi)
        fail(k, "element " + std::to_string(out.size() + 1) + " (" + std::to_string(v) + ") is out of range [" +
                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
      out.push_back(v);
    }
    return out;
  }
  // true / false only (toml++ would read 1 and 0 as booleans).
  std::vector<bool> booleans(const std::string& k, std::size_t want) {
    used_.insert(k);
    const toml::array* a = t_.get_as<toml::array>(k);
    const std::string expected = "expected an array of " + std::to_string(want) + " booleans (true / false)";
    if (!a || a->size() != want) fail(k, expected);
    std::vector<bool> out;
    for (const auto& e : *a) {
      if (!e.is_boolean()) fail(k, expected);
      out.push_back(*e.value<bool>());
    }
    return out;
  }
  std::vector<std::string> strings(const std::string& k, std::size_t want) {
    used_.insert(k);
    const toml::array* a = t_.get_as<toml::array>(k);
    if (!a || (want && a->size() != want))
      fail(k,
           std::string(t_.contains(k) ? "" : "missing: ") +
               (want ? "expected an array of " + std::to_string(want) + " strings" : "expected an array of strings"));
    std::vector<std::string> out;
    for (const auto& e : *a) {
      auto v = e.value<std::string>();
      if (!v || !e.is_string()) fail(k, "every element must be a string");
      out.push_back(*v);
    }
    return out;
  }
  const toml::table* table(const std::string& k) {
    used_.insert(k);
    const toml::node* n = t_.get(k);
    if (n && !n->is_table()) fail(k, "expected a table");
    return n ? n->as_table() : nullptr;
  }
  const std::string& where() const { return where_; }
  void finish() const {
    for (const auto& [k, v] : t_) {
      const std::string key(k.str());
      if (!used_.count(key)) {
        std::string allowed;
        for (const auto& u : used_) allowed += (allowed.empty() ? "" : ", ") + u;
        throw InputError(where_ + ": unknown key '" + key + "' (allowed here: " + allowed + ")");
      }
    }
  }

 private:
  const toml::table& t_;
  std::string where_;
  std::set<std::string> used_;
};

inline std::vector<const toml::table*> array_of_tables(Reader& top, const toml::table& root, const std::string& key) {
  top.has(key);
  std::vector<const toml::table*> out;
  const toml::node* n = root.get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) top.fail(key, "expected an array of tables, written [[" + key + "]]");
  for (const auto& e : *a) {
    if (!e.is_table()) top.fail(key, "expected an array of tables, written [[" + key + "]]");
    out.push_back(e.as_table());
  }
  return out;
}

// The text of a config file; InputError naming it if it cannot be read.
inline std::string read_config_file(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw InputError("config file '" + path + "': cannot open it (it does not exist)");
  if (!std::filesystem::is_regular_file(status))
    throw InputError("config file '" + path + "': not a regular file (a directory, device or pipe)");
  constexpr std::uintmax_t kMax = 16u << 20;
  if (std::filesystem::file_size(path, ec) > kMax)
    throw InputError("config file '" + path + "': larger than 16 MiB, not a config");
  std::ifstream in(path);
  if (!in) throw InputError("config file '" + path + "': cannot open it (no permission?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": TOML syntax error: " << e.description();
    throw InputError(s.str());
  }
}

}  // namespace demcal::io
