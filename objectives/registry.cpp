#include "objectives/registry.hpp"

#include "core/error.hpp"

namespace demcal::objectives {

const std::vector<ObjectiveInfo>& objectives() {
  static const std::vector<ObjectiveInfo> table = {
      {"angle_of_repose", "(mean over seeds of the simulated AoR - the measured AoR)^2, deg^2"},
      {"piv_field",
       "mean over stages of RMS(w_dem - w_piv) / max|w_piv| over common valid subsets "
       "(+ tc_weight ((T_c,dem - T_c,piv) / T_c,piv)^2)"},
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

}  // namespace demcal::objectives
