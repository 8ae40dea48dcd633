#include "contact/registry.hpp"

#include "core/error.hpp"

namespace demcal {

const std::vector<ContactModelInfo>& contact_models() {
  static const std::vector<ContactModelInfo> table = {
      {"hertz_mindlin_epsd2",
       "Hertz normal + restitution damping, Mindlin history spring with Coulomb limit, EPSD2 rolling "
       "(LIGGGHTS: model hertz tangential history rolling_friction epsd2)"},
  };
  return table;
}

const ContactModelInfo& find_contact_model(const std::string& name) {
  std::string known;
  for (const auto& m : contact_models()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw InputError("unknown contact model '" + name + "' (known: " + known + ")");
}

}  // namespace demcal
