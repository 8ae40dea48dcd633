// SPDX-License-Identifier: GPL-3.0-or-later
#include "measure/contact_stats.hpp"

#include <cmath>

namespace demcal::measure {

ContactStats contact_stats(const std::vector<double>& f, std::size_t particles, double strong_factor) {
  ContactStats s;
  s.contacts = f.size();
  if (particles > 0) s.coordination = 2.0 * static_cast<double>(f.size()) / static_cast<double>(particles);
  if (f.empty()) return s;
  double sum = 0.0;
  for (double x : f) sum += std::fabs(x);
  s.mean_force = sum / f.size();
  for (double x : f)
    if (std::fabs(x) > strong_factor * s.mean_force) ++s.strong;
  s.strong_fraction = static_cast<double>(s.strong) / f.size();
  return s;
}

void ZoneShare::add(double f, double domain_mean, double strong_factor) {
  ++contacts;
  if (std::fabs(f) > strong_factor * domain_mean) ++strong;
}

double ZoneShare::fraction() const {
  return contacts == 0 ? NAN : static_cast<double>(strong) / static_cast<double>(contacts);
}

}  // namespace demcal::measure
