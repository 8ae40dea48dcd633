// SPDX-License-Identifier: GPL-3.0-or-later
// Contact-network statistics of section 5.4 of the paper (Fig. 16a):
//   strong contact: a particle-particle contact whose normal force exceeds `strong_factor` (2) x the
//   mean normal force of all particle-particle contacts in the domain at that instant; the strong
//   fraction is their share of all particle-particle contacts.
//   coordination number Z = 2 C / N: C particle-particle contacts among N particles (wall contacts
//   are not counted: they are not part of the grain network).
#pragma once
#include <cstddef>
#include <vector>

namespace demcal::measure {

struct ContactStats {
  std::size_t contacts = 0, strong = 0;
  double mean_force = 0.0;       // N
  double strong_fraction = 0.0;  // strong / contacts (0 without contacts)
  double coordination = 0.0;     // 2 contacts / particles (0 without particles)
};

// `normal_forces`: one entry per particle-particle contact (N).
ContactStats contact_stats(const std::vector<double>& normal_forces, std::size_t particles, double strong_factor = 2.0);

// The strong share within a zone of the domain (issue 27: the zone above the gate beside the whole
// domain): of the contacts whose point lies in the zone, those stronger than strong_factor x the
// DOMAIN's mean normal force (the definition stays the domain's; only the counting is local).
// fraction() is NaN where the zone holds no contact.
struct ZoneShare {
  std::size_t contacts = 0, strong = 0;
  void add(double normal_force, double domain_mean, double strong_factor = 2.0);
  double fraction() const;
};

}  // namespace demcal::measure
