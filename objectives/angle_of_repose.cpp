// SPDX-License-Identifier: GPL-3.0-or-later
#include "objectives/angle_of_repose.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/stats.hpp"

namespace demcal::objectives {

AngleOfReposeObjective::AngleOfReposeObjective(double target_deg) : target_(target_deg) {
  if (!(target_deg > 0.0 && target_deg < 90.0))
    throw InputError("angle_of_repose objective: target " + std::to_string(target_deg) + " deg must be in (0, 90)");
}

AngleOfReposeMisfit AngleOfReposeObjective::operator()(const std::vector<double>& a) const {
  if (a.empty()) throw InputError("angle_of_repose objective: no angle was measured");
  for (double v : a)
    if (!std::isfinite(v)) throw InputError("angle_of_repose objective: a measured angle is not finite");
  const SampleStats st = sample_stats(a);
  AngleOfReposeMisfit m;
  m.mean_deg = st.mean;
  m.standard_error = st.standard_error;
  m.misfit = (m.mean_deg - target_) * (m.mean_deg - target_);
  return m;
}

}  // namespace demcal::objectives
