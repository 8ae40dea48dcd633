// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/memory.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace demcal {

std::size_t available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string key;
    std::size_t kib = 0;
    if (s >> key >> kib && key == "MemAvailable:") return kib * 1024;
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) : 0;
}

void require_memory(double bytes, const std::string& what, const std::string& how) {
  const std::size_t have = available_memory_bytes();
  if (have == 0 || bytes <= static_cast<double>(have)) return;
  char need[64], avail[64];  // the numbers only: `how` may be long (it was cut at 160 characters)
  std::snprintf(need, sizeof need, "%.3g", bytes / 1073741824.0);
  std::snprintf(avail, sizeof avail, "%.1f", static_cast<double>(have) / 1073741824.0);
  throw InputError(what + " needs about " + need + " GiB (" + how + "), more than the " + avail +
                   " GiB this machine has available");
}

}  // namespace demcal
