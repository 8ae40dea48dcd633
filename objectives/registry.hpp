// SPDX-License-Identifier: GPL-3.0-or-later
// The one table of objectives a calibration config may name.
//
// How to add one: write it in objectives/<name>.{hpp,cpp} (an Objective of objectives/objective.hpp)
// with its formula in the header, add one row in registry.cpp, and a test in tests/objectives/
// against hand-computed values.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "objectives/objective.hpp"

namespace demcal::objectives {

// What a study's [[objective]] table gives a builder.
struct ObjectiveInputs {
  std::string measurement;  // "" = the kind's default
  double target = 0.0;
  double scale = 1.0;
  PivEnsembleSettings piv;  // piv_field
};

struct ObjectiveInfo {
  std::string name;
  std::string formula;  // one line, for --help and logs
  std::function<std::unique_ptr<Objective>(const ObjectiveInputs&)> make;
};

// The objective `kind` built from its inputs (InputError for an unknown kind or bad inputs).
std::unique_ptr<Objective> make_objective(const std::string& kind, const ObjectiveInputs& inputs);

const std::vector<ObjectiveInfo>& objectives();
const ObjectiveInfo& find_objective(const std::string& name);  // InputError listing the known names

}  // namespace demcal::objectives
