// The one table of objectives a calibration config may name.
//
// How to add one: write it in objectives/<name>.{hpp,cpp} with its formula in the header, add one
// row below, and a test in tests/objectives/ against hand-computed values.
#pragma once
#include <string>
#include <vector>

namespace demcal::objectives {

struct ObjectiveInfo {
  std::string name;
  std::string formula;  // one line, for --help and logs
};

const std::vector<ObjectiveInfo>& objectives();
const ObjectiveInfo& find_objective(const std::string& name);  // InputError listing the known names

}  // namespace demcal::objectives
