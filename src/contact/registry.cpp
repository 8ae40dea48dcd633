// SPDX-License-Identifier: GPL-3.0-or-later
#include "contact/registry.hpp"

#include <cmath>

#include "core/dispatch.hpp"
#include "core/error.hpp"

namespace demcal {

namespace {

void needs_no_springs(const Interaction& in, const std::string& where) {
  if (in.normal_stiffness != 0.0 || in.tangential_stiffness != 0.0)
    throw InputError(where +
                     ": normal_stiffness / tangential_stiffness belong to hooke_history; this law takes its "
                     "stiffness from the materials' Young's moduli");
}

void needs_springs(const Interaction& in, const std::string& where) {
  if (!(in.normal_stiffness > 0.0) || !std::isfinite(in.normal_stiffness))
    throw InputError(where + ": hooke_history needs normal_stiffness > 0 (N/m)");
  if (!(in.tangential_stiffness >= 0.0) || !std::isfinite(in.tangential_stiffness))
    throw InputError(where + ": tangential_stiffness must be >= 0 (N/m; 0 = 2/7 of normal_stiffness)");
  if (in.rolling_friction != 0.0)
    throw InputError(where +
                     ": hooke_history has no rolling resistance (LAMMPS gran/hooke/history): set "
                     "rolling_friction = 0, or choose hertz_mindlin_epsd2 / hertz_mindlin_cdt");
}

// The block path of each law, one clone per instruction set (core/dispatch.hpp): the law is inlined
// into each clone, so its SIMD lanes are AVX-512, AVX2 or SSE2 wide (8, 4 or 2 contacts at once).
template <class Law>
[[gnu::always_inline]] inline void batch_body(ContactBatch& b, int n, double dt) {
  evaluate_batch<Law>(b, n, dt);
}
DEMCAL_KERNEL_CLONES(void, epsd2_batch, batch_body<HertzMindlinEpsd2>, (ContactBatch & b, int n, double dt), (b, n, dt))
DEMCAL_KERNEL_CLONES(void, cdt_batch, batch_body<HertzMindlinCdt>, (ContactBatch & b, int n, double dt), (b, n, dt))
DEMCAL_KERNEL_CLONES(void, hooke_batch, batch_body<HookeHistory>, (ContactBatch & b, int n, double dt), (b, n, dt))
template <class Law>
[[gnu::always_inline]] inline void law_batch_body(LawBatch& b, int n, double dt) {
  evaluate_law_batch<Law>(b, n, dt);
}
DEMCAL_KERNEL_CLONES(void, epsd2_law_batch, law_batch_body<HertzMindlinEpsd2>, (LawBatch & b, int n, double dt),
                     (b, n, dt))
DEMCAL_KERNEL_CLONES(void, cdt_law_batch, law_batch_body<HertzMindlinCdt>, (LawBatch & b, int n, double dt), (b, n, dt))
DEMCAL_KERNEL_CLONES(void, hooke_law_batch, law_batch_body<HookeHistory>, (LawBatch & b, int n, double dt), (b, n, dt))

}  // namespace

const std::vector<ContactModel>& contact_models() {
  static const std::vector<ContactModel> table = {
      {"hertz_mindlin_epsd2",
       "Hertz normal + restitution damping, Mindlin history spring with Coulomb limit, EPSD2 rolling "
       "(LIGGGHTS: model hertz tangential history rolling_friction epsd2)",
       epsd2_batch, epsd2_law_batch, evaluate_contact<HertzMindlinEpsd2>, contact_normal_force<HertzMindlinEpsd2>,
       needs_no_springs},
      {"hertz_mindlin_cdt",
       "Hertz normal + restitution damping, Mindlin history spring with Coulomb limit, constant directional "
       "torque rolling (LIGGGHTS: rolling_friction cdt; EDEM rolling friction type A)",
       cdt_batch, cdt_law_batch, evaluate_contact<HertzMindlinCdt>, contact_normal_force<HertzMindlinCdt>,
       needs_no_springs},
      {"hooke_history",
       "linear spring-dashpot normal (damping from the restitution), linear tangential spring with history and "
       "Coulomb limit, no rolling resistance (LAMMPS: pair_style gran/hooke/history)",
       hooke_batch, hooke_law_batch, evaluate_contact<HookeHistory>, contact_normal_force<HookeHistory>, needs_springs},
  };
  return table;
}

const ContactModel& find_contact_model(const std::string& name) {
  std::string known;
  for (const auto& m : contact_models()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw InputError("unknown contact model '" + name + "' (known: " + known + ")");
}

const ContactModel& default_contact_model() { return contact_models().front(); }

}  // namespace demcal
