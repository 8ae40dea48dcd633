// SPDX-License-Identifier: GPL-3.0-or-later
#include "objectives/piv_field.hpp"

#include <algorithm>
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
  if (!s_.frame_weights.empty() && s_.frame_weights.size() != measured_.size())
    throw InputError("piv_field objective: " + std::to_string(s_.frame_weights.size()) + " frame weights for " +
                     std::to_string(measured_.size()) + " frames");
  const std::size_t zones = zone_names(s_.zone_edges).size();
  if (!s_.zone_weights.empty() && s_.zone_weights.size() != zones)
    throw InputError("piv_field objective: " + std::to_string(s_.zone_weights.size()) + " zone weights for " +
                     std::to_string(zones) + " zones");
  double frames = 0, zone_sum = 0;
  for (double w : s_.frame_weights) {
    if (!(w >= 0 && std::isfinite(w))) throw InputError("piv_field objective: frame weights must be finite and >= 0");
    frames += w;
  }
  for (double w : s_.zone_weights) {
    if (!(w >= 0 && std::isfinite(w))) throw InputError("piv_field objective: zone weights must be finite and >= 0");
    zone_sum += w;
  }
  if (s_.zncc_weights)
    for (std::size_t k = 0; k < measured_.size(); ++k)
      if (measured_[k].zncc.size() != measured_[k].u.size())
        throw InputError("piv_field objective: zncc_weights needs each subset's ZNCC, and measured field " +
                         std::to_string(k + 1) +
                         (measured_[k].source.empty() ? "" : " ('" + measured_[k].source + "')") +
                         " has none (a PIV CSV's 'zncc' column)");
  if (!s_.frame_weights.empty() && !(frames > 0)) throw InputError("piv_field objective: every frame weight is 0");
  if (!s_.zone_weights.empty() && !(zone_sum > 0)) throw InputError("piv_field objective: every zone weight is 0");
}

std::vector<std::string> zone_names(const std::vector<double>& e) {
  if (e.empty()) return {"all"};
  if (e.size() != 2 || !(e[0] > 0) || !(e[1] > e[0]) || !std::isfinite(e[1]))
    throw InputError("piv_field objective: zone_edges must be two |x| edges 0 < a < b (m)");
  return {"gate", "flanks", "outside"};
}

PivFieldMisfit PivFieldObjective::operator()(const std::vector<measure::DisplacementGrid>& sim, double tc_sim) const {
  if (sim.size() != measured_.size())
    throw InputError("piv_field objective: " + std::to_string(sim.size()) + " simulated stages for " +
                     std::to_string(measured_.size()) + " measured");
  PivFieldMisfit out;
  double sum = 0, frame_weights = 0;
  for (std::size_t k = 0; k < sim.size(); ++k) {
    const auto& a = sim[k];
    const auto& b = measured_[k];
    if (a.nx != b.nx || a.nz != b.nz || std::fabs(a.x0 - b.x0) > 1e-9 || std::fabs(a.z0 - b.z0) > 1e-9 ||
        std::fabs(a.dx - b.dx) > 1e-12 || std::fabs(a.dz - b.dz) > 1e-12)
      throw InputError("piv_field objective, stage " + std::to_string(k) +
                       ": the simulated grid differs from the measured");
    const std::size_t zones = zone_names(s_.zone_edges).size();
    std::vector<double> zse(zones, 0.0);
    std::vector<int> zn(zones, 0);
    double se = 0, weights = 0, mx = 0;
    int n = 0;
    for (std::size_t i = 0; i < a.u.size(); ++i) {
      if (!a.valid[i] || !b.valid[i]) continue;
      const double dw = a.w[i] - b.w[i], du = s_.both_components ? a.u[i] - b.u[i] : 0.0;
      std::size_t z = 0;
      if (!s_.zone_edges.empty()) {
        const double ax = std::fabs(b.x0 + static_cast<double>(i % static_cast<std::size_t>(b.nx)) * b.dx);
        z = ax < s_.zone_edges[0] ? 0 : ax < s_.zone_edges[1] ? 1 : 2;
      }
      double v = s_.zone_weights.empty() ? 1.0 : s_.zone_weights[z];
      if (s_.zncc_weights) v /= std::max(1.0 - (std::isfinite(b.zncc[i]) ? b.zncc[i] : 0.0), 1e-3);
      se += v * (dw * dw + du * du);
      weights += v;
      zse[z] += dw * dw + du * du, ++zn[z];
      mx = std::max(mx, s_.both_components ? std::hypot(b.u[i], b.w[i]) : std::fabs(b.w[i]));
      ++n;
    }
    if (n == 0)
      throw InputError("piv_field objective, stage " + std::to_string(k) + ": no node is valid in both fields");
    if (!(mx > 0)) throw InputError("piv_field objective, stage " + std::to_string(k) + ": the measured field is zero");
    if (!(weights > 0))
      throw InputError("piv_field objective, stage " + std::to_string(k) + ": every compared node has zone weight 0");
    const double e = std::sqrt(se / weights) / mx;
    out.stage_errors.push_back(e);
    out.stage_nodes.push_back(n);
    std::vector<double> ze(zones);
    for (std::size_t z = 0; z < zones; ++z) ze[z] = zn[z] > 0 ? std::sqrt(zse[z] / zn[z]) / mx : NAN;
    out.zone_errors.push_back(ze);
    const double W = s_.frame_weights.empty() ? 1.0 : s_.frame_weights[k];
    sum += W * e;
    frame_weights += W;
  }
  out.misfit = sum / frame_weights;
  if (s_.tc_weight > 0) {
    if (!(tc_sim > 0)) throw InputError("piv_field objective: the simulated T_c must be > 0 (the run reached no T_c?)");
    const double r = (tc_sim - tc_measured_) / tc_measured_;
    out.tc_term = s_.tc_weight * r * r;
    out.misfit += out.tc_term;
  }
  return out;
}

}  // namespace demcal::objectives
