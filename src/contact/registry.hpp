// The one table of contact models a config may name. The core evaluates the composed law of
// contact_law.hpp in its hot loop; this table is what the config layer validates against.
//
// How to add a model: write its law as a pure function in its own header (like epsd2_rolling.hpp),
// compose it in contact_law.hpp, add one row below, and add a test in tests/contact/ that checks it
// against a closed-form or published value.
#pragma once
#include <string>
#include <vector>

namespace demcal {

struct ContactModelInfo {
  std::string name;         // as written in a config
  std::string description;  // one line for `demcal --help` and error messages
};

const std::vector<ContactModelInfo>& contact_models();
// Throws InputError listing the known names when `name` is not one of them.
const ContactModelInfo& find_contact_model(const std::string& name);

}  // namespace demcal
