// SPDX-License-Identifier: GPL-3.0-or-later
#include "objectives/piv_field.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace demcal::objectives {

PivFieldObjective::PivFieldObjective(std::vector<measure::DisplacementGrid> measured, PivFieldSettings s,
                                     double tc_measured)
    : measured_(std::move(measured)), s_(s), tc_measured_(tc_measured) {
  if (measured_.empty()) throw InputError("piv_field objective: no measured stage");
  if (s_.tc_weight < 0) throw InputError("piv_field objective: tc_weight must be >= 0");
  if (s_.tc_weight > 0 && !(tc_measured_ > 0)) throw InputError("piv_field objective: the measured T_c must be > 0");
}

PivFieldMisfit PivFieldObjective::operator()(const std::vector<measure::DisplacementGrid>& sim, double tc_sim) const {
  if (sim.size() != measured_.size())
    throw InputError("piv_field objective: " + std::to_string(sim.size()) + " simulated stages for " +
                     std::to_string(measured_.size()) + " measured");
  PivFieldMisfit out;
  double sum = 0;
  for (std::size_t k = 0; k < sim.size(); ++k) {
    const auto& a = sim[k];
    const auto& b = measured_[k];
    if (a.nx != b.nx || a.nz != b.nz || std::fabs(a.x0 - b.x0) > 1e-9 || std::fabs(a.z0 - b.z0) > 1e-9 ||
        std::fabs(a.dx - b.dx) > 1e-12 || std::fabs(a.dz - b.dz) > 1e-12)
      throw InputError("piv_field objective, stage " + std::to_string(k) +
                       ": the simulated grid differs from the measured");
    double se = 0, mx = 0;
    int n = 0;
    for (std::size_t i = 0; i < a.u.size(); ++i) {
      if (!a.valid[i] || !b.valid[i]) continue;
      const double dw = a.w[i] - b.w[i], du = s_.both_components ? a.u[i] - b.u[i] : 0.0;
      se += dw * dw + du * du;
      mx = std::max(mx, s_.both_components ? std::hypot(b.u[i], b.w[i]) : std::fabs(b.w[i]));
      ++n;
    }
    if (n == 0)
      throw InputError("piv_field objective, stage " + std::to_string(k) + ": no node is valid in both fields");
    if (!(mx > 0)) throw InputError("piv_field objective, stage " + std::to_string(k) + ": the measured field is zero");
    const double e = std::sqrt(se / n) / mx;
    out.stage_errors.push_back(e);
    out.stage_nodes.push_back(n);
    sum += e;
  }
  out.misfit = sum / sim.size();
  if (s_.tc_weight > 0) {
    if (!(tc_sim > 0)) throw InputError("piv_field objective: the simulated T_c must be > 0 (the run reached no T_c?)");
    const double r = (tc_sim - tc_measured_) / tc_measured_;
    out.tc_term = s_.tc_weight * r * r;
    out.misfit += out.tc_term;
  }
  return out;
}

}  // namespace demcal::objectives
