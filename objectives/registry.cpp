// SPDX-License-Identifier: GPL-3.0-or-later
#include "objectives/registry.hpp"

#include "core/error.hpp"

namespace demcal::objectives {

const std::vector<ObjectiveInfo>& objectives() {
  static const std::vector<ObjectiveInfo> table = {
      {"angle_of_repose", "(mean over seeds of the simulated AoR - the measured AoR)^2, deg^2",
       [](const ObjectiveInputs& in) {
         if (!(in.target > 0.0 && in.target < 90.0))
           throw InputError("angle_of_repose objective: target " + std::to_string(in.target) +
                            " deg must be in (0, 90)");
         return std::make_unique<MeasurementObjective>(in.measurement.empty() ? "aor_silhouette_deg" : in.measurement,
                                                       in.target, 1.0);
       }},
      {"piv_field",
       "mean over stages of RMS(w_dem - w_piv) / max|w_piv| over common valid subsets "
       "(+ tc_weight ((T_c,dem - T_c,piv) / T_c,piv)^2); in a study of [[objective]] tables, of the "
       "ensemble-mean DEM field over the seeds",
       [](const ObjectiveInputs& in) { return std::make_unique<PivEnsembleObjective>(in.piv); }},
      {"measurement", "((mean over seeds of a named measurement - target) / scale)^2",
       [](const ObjectiveInputs& in) {
         if (in.measurement.empty()) throw InputError("objective \"measurement\" needs the measurement's name");
         return std::make_unique<MeasurementObjective>(in.measurement, in.target, in.scale);
       }},
  };
  return table;
}

const ObjectiveInfo& find_objective(const std::string& name) {
  std::string known;
  for (const auto& o : objectives()) {
    if (o.name == name) return o;
    known += (known.empty() ? "" : ", ") + o.name;
  }
  throw InputError("unknown objective '" + name + "' (known: " + known + ")");
}

std::unique_ptr<Objective> make_objective(const std::string& kind, const ObjectiveInputs& inputs) {
  return find_objective(kind).make(inputs);
}

}  // namespace demcal::objectives
