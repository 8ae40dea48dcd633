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

// The block path of a law, cloned per instruction set (core/dispatch.hpp): the law is inlined
// into each clone, so its SIMD lanes are AVX-512, AVX2 or SSE2 as the CPU allows.
template <class Law>
DEMCAL_HOT_KERNEL void dispatched_batch(ContactBatch& b, int n, double dt) {
  evaluate_batch<Law>(b, n, dt);
}

}  // namespace

const std::vector<ContactModel>& contact_models() {
  static const std::vector<ContactModel> table = {
      {"hertz_mindlin_epsd2",
       "Hertz normal + restitution damping, Mindlin history spring with Coulomb limit, EPSD2 rolling "
       "(LIGGGHTS: model hertz tangential history rolling_friction epsd2)",
       dispatched_batch<HertzMindlinEpsd2>, evaluate_contact<HertzMindlinEpsd2>,
       contact_normal_force<HertzMindlinEpsd2>, needs_no_springs},
      {"hertz_mindlin_cdt",
       "Hertz normal + restitution damping, Mindlin history spring with Coulomb limit, constant directional "
       "torque rolling (LIGGGHTS: rolling_friction cdt; EDEM rolling friction type A)",
       dispatched_batch<HertzMindlinCdt>, evaluate_contact<HertzMindlinCdt>, contact_normal_force<HertzMindlinCdt>,
       needs_no_springs},
      {"hooke_history",
       "linear spring-dashpot normal (damping from the restitution), linear tangential spring with history and "
       "Coulomb limit, no rolling resistance (LAMMPS: pair_style gran/hooke/history)",
       dispatched_batch<HookeHistory>, evaluate_contact<HookeHistory>, contact_normal_force<HookeHistory>,
       needs_springs},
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

const char* kernel_isa() {
#if DEMCAL_HAVE_CLONES
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) return "x86-64-v4 (AVX-512)";
  if (__builtin_cpu_supports("x86-64-v3")) return "x86-64-v3 (AVX2)";
  return "x86-64 (SSE2)";
#elif defined(DEMCAL_NATIVE_BUILD)
  return "native (-march=native)";
#else
  return "the build's target";
#endif
}

}  // namespace demcal
