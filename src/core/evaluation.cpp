// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/evaluation.hpp"

#include "core/bytes.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace demcal {

double particle_steps(const Evaluation& e) {
  static const std::string kName = "particle_steps";
  double steps = 0.0;
  for (const auto& [name, per_seed] : e.measurements) {
    const bool match = name == kName || (name.size() > kName.size() + 1 && name.ends_with("." + kName));
    if (!match) continue;
    for (const double v : per_seed)
      if (std::isfinite(v)) steps += v;
  }
  return steps;
}

namespace {

using bytes::put;
template <class T>
T get(const std::string& s, std::size_t& at) {
  return bytes::get<T>(s, at, "truncated evaluation message");
}
template <class T>
void put_vec(std::string& s, const std::vector<T>& v) {
  put<std::uint64_t>(s, v.size());
  for (const T& x : v) put(s, x);
}
template <class T>
std::vector<T> get_vec(const std::string& s, std::size_t& at) {
  const auto n = get<std::uint64_t>(s, at);
  if (n > (s.size() - at) / sizeof(T)) throw std::runtime_error("truncated evaluation message");
  std::vector<T> v(n);
  for (T& x : v) x = get<T>(s, at);
  return v;
}
void put_text(std::string& s, const std::string& t) {
  put<std::uint64_t>(s, t.size());
  s += t;
}
std::string get_text(const std::string& s, std::size_t& at) {
  const auto n = get<std::uint64_t>(s, at);
  if (n > s.size() - at) throw std::runtime_error("truncated evaluation message");
  std::string t = s.substr(at, n);
  at += n;
  return t;
}

}  // namespace

std::string pack_evaluation(const Evaluation& e) {
  std::string s;
  put<std::int64_t>(s, e.index);
  put_vec(s, e.x);
  put_vec(s, e.seeds);
  put_vec(s, e.values);
  put(s, e.objective);
  put<std::uint8_t>(s, e.failed);
  put_text(s, e.message);
  put_text(s, e.notes);
  put(s, e.wall_seconds);
  put<std::uint64_t>(s, e.measurements.size());
  for (const auto& [name, v] : e.measurements) {
    put_text(s, name);
    put_vec(s, v);
  }
  return s;
}

Evaluation unpack_evaluation(const std::string& s) {
  Evaluation e;
  std::size_t at = 0;
  e.index = get<std::int64_t>(s, at);
  e.x = get_vec<double>(s, at);
  e.seeds = get_vec<std::uint64_t>(s, at);
  e.values = get_vec<double>(s, at);
  e.objective = get<double>(s, at);
  e.failed = get<std::uint8_t>(s, at) != 0;
  e.message = get_text(s, at);
  e.notes = get_text(s, at);
  e.wall_seconds = get<double>(s, at);
  if (at == s.size()) return e;  // a record of demcal before measurements were kept
  const auto n = get<std::uint64_t>(s, at);
  if (n > s.size() - at) throw std::runtime_error("truncated evaluation message");
  for (std::uint64_t k = 0; k < n; ++k) {
    std::string name = get_text(s, at);
    e.measurements[name] = get_vec<double>(s, at);
  }
  return e;
}

}  // namespace demcal
