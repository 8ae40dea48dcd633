// SPDX-License-Identifier: GPL-3.0-or-later
// Plain values in and out of a byte string, in the machine's native layout: the framing of the
// serialised evaluations (core/evaluation), of the MPI messages (calib/batch) and of the
// evaluation log's journal records (io/evaluation_log). One definition for all three.
#pragma once
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace demcal::bytes {

template <class T>
void put(std::string& s, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// The value at `at` (advanced past it); false, with `at` unchanged, where the string ends first.
template <class T>
bool try_get(const std::string& s, std::size_t& at, T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  if (at > s.size() || s.size() - at < sizeof v) return false;
  std::memcpy(&v, s.data() + at, sizeof v);
  at += sizeof v;
  return true;
}

// The value at `at`; std::runtime_error naming `what` where the string ends first.
template <class T>
T get(const std::string& s, std::size_t& at, const char* what = "truncated message") {
  T v;
  if (!try_get(s, at, v)) throw std::runtime_error(what);
  return v;
}

}  // namespace demcal::bytes
