#include "objectives/angle_of_repose.hpp"

#include <cmath>

#include "core/error.hpp"

namespace demcal::objectives {

AngleOfReposeObjective::AngleOfReposeObjective(double target_deg) : target_(target_deg) {
  if (!(target_deg > 0.0 && target_deg < 90.0))
    throw InputError("angle_of_repose objective: target " + std::to_string(target_deg) + " deg must be in (0, 90)");
}

AngleOfReposeMisfit AngleOfReposeObjective::operator()(const std::vector<double>& a) const {
  if (a.empty()) throw InputError("angle_of_repose objective: no angle was measured");
  AngleOfReposeMisfit m;
  for (double v : a) {
    if (!std::isfinite(v)) throw InputError("angle_of_repose objective: a measured angle is not finite");
    m.mean_deg += v / a.size();
  }
  if (a.size() > 1) {
    double s2 = 0;
    for (double v : a) s2 += (v - m.mean_deg) * (v - m.mean_deg);
    m.standard_error = std::sqrt(s2 / (a.size() - 1) / a.size());
  }
  m.misfit = (m.mean_deg - target_) * (m.mean_deg - target_);
  return m;
}

}  // namespace demcal::objectives
