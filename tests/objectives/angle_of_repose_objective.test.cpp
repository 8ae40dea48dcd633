// SPDX-License-Identifier: GPL-3.0-or-later
// The angle-of-repose misfit (the registry's angle_of_repose row, the one objective every study
// form uses) against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "objectives/registry.hpp"

using namespace demcal;
using namespace demcal::objectives;

namespace {
ObjectiveInputs target(double t) {
  ObjectiveInputs in;
  in.target = t;
  return in;
}
TermValue misfit_of(double t, const std::vector<double>& angles) {
  std::vector<measure::Measurements> m(angles.size());
  std::vector<const measure::Measurements*> seeds;
  for (std::size_t k = 0; k < angles.size(); ++k)
    m[k].scalars["aor_silhouette_deg"] = angles[k], seeds.push_back(&m[k]);
  return make_objective("angle_of_repose", target(t))->operator()(seeds);
}
}  // namespace

TEST(AngleOfReposeObjective, MeanMisfitAndStandardError) {
  const auto f = make_objective("angle_of_repose", target(29.0));
  // Seeds give 28, 30, 31: mean 29.667, misfit 0.4444, s = 1.5275, standard error 0.8819.
  const TermValue m = misfit_of(29.0, {28.0, 30.0, 31.0});
  EXPECT_NEAR(m.mean, 89.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.misfit, 4.0 / 9.0, 1e-12);
  // its noise from the standard error e = 0.8819: 2 |m - target| e + e^2
  const double e = std::sqrt(7.0 / 3.0 / 3.0);
  EXPECT_NEAR(f->misfit_noise(m), 2 * (89.0 / 3.0 - 29.0) * e + e * e, 1e-12);
  EXPECT_EQ(misfit_of(29.0, {29.0}).misfit, 0.0);
  EXPECT_EQ(f->misfit_noise(misfit_of(29.0, {29.0})), 0.0);
}

TEST(AngleOfReposeObjective, BadInputAndRegistry) {
  EXPECT_THROW(make_objective("angle_of_repose", target(95.0)), InputError);
  EXPECT_THROW(misfit_of(29.0, {}), InputError);
  EXPECT_THROW(misfit_of(29.0, {NAN}), InputError);
  EXPECT_EQ(find_objective("angle_of_repose").name, "angle_of_repose");
  EXPECT_THROW(find_objective("piv"), InputError);
}
