// SPDX-License-Identifier: GPL-3.0-or-later
// The lifting cylinder's angle-of-repose estimators and an evaluation's per-seed values of one of
// its measurements, as the calibration's stages, its carried runs and its size bridge read them.
#pragma once
#include <string>
#include <vector>

#include "core/evaluation.hpp"

namespace demcal::engine {

inline constexpr const char* kAorEstimators[] = {"silhouette", "profile", "cone"};

// The per-seed values of measurement `name` (the engine's key "lifting_cylinder.<name>"; a log
// written before the engine ran the stages keys it "<name>"); nullptr where it was not logged.
inline const std::vector<double>* aor_seed_values(const Evaluation& e, const std::string& name) {
  for (const std::string& key : {"lifting_cylinder." + name, name})
    if (const auto it = e.measurements.find(key); it != e.measurements.end()) return &it->second;
  return nullptr;
}

}  // namespace demcal::engine
