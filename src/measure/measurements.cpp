// SPDX-License-Identifier: GPL-3.0-or-later
#include "measure/measurements.hpp"

#include "core/error.hpp"

namespace demcal::measure {

double Measurements::scalar(const std::string& name) const {
  const auto it = scalars.find(name);
  if (it != scalars.end()) return it->second;
  std::string known;
  for (const auto& [k, v] : scalars) known += (known.empty() ? "" : ", ") + k;
  throw InputError("measurement '" + name + "' was not measured (measured: " + known + ")");
}

}  // namespace demcal::measure
