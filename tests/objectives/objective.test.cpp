// SPDX-License-Identifier: GPL-3.0-or-later
// The engine's objective kinds against hand-computed values (objectives/objective.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "objectives/objective.hpp"
#include "objectives/registry.hpp"

using namespace demcal;
using namespace demcal::objectives;

namespace {

measure::Measurements with(const std::string& name, double v) {
  measure::Measurements m;
  m.scalars[name] = v;
  return m;
}

measure::DisplacementGrid grid(std::vector<double> w, std::vector<unsigned char> valid) {
  measure::DisplacementGrid g = measure::make_displacement_grid(0, 0, 1e-3, 1e-3, static_cast<int>(w.size()), 1);
  g.w = std::move(w);
  g.u.assign(g.w.size(), 0.0);
  g.valid = std::move(valid);
  return g;
}

}  // namespace

TEST(MeasurementObjective, SquaredDistanceOfTheSeedMeanFromTheTargetInUnitsOfScale) {
  const auto a = with("aor_silhouette_deg", 20.0), b = with("aor_silhouette_deg", 23.0);
  const TermValue v = MeasurementObjective("aor_silhouette_deg", 21.0, 0.5)({&a, &b});
  EXPECT_DOUBLE_EQ(v.mean, 21.5);
  EXPECT_DOUBLE_EQ(v.misfit, 1.0);  // ((21.5 - 21) / 0.5)^2
  EXPECT_EQ(v.per_seed, (std::vector<double>{20.0, 23.0}));
  // the registry's angle_of_repose row: silhouette by default, scale 1 deg (deg^2, as before)
  ObjectiveInputs in;
  in.target = 20.5;
  EXPECT_DOUBLE_EQ((*make_objective("angle_of_repose", in))({&a, &b}).misfit, 1.0);
  const auto c = with("void_ratio", 0.6);
  EXPECT_THROW(MeasurementObjective("aor_silhouette_deg", 21.0, 1.0)({&c}), InputError);  // not measured
  EXPECT_THROW(MeasurementObjective("x", 1.0, 0.0), InputError);
  EXPECT_THROW(make_objective("volume", in), InputError);
  EXPECT_THROW(make_objective("measurement", in), InputError);  // needs a name
}

TEST(PivEnsembleObjective, ComparesTheLabFieldWithTheNodeWiseMeanOfTheSeeds) {
  // lab w = -2, -4 mm; seeds w = (-1, -3) and (-3, invalid): ensemble (-2, -3).
  PivEnsembleSettings s;
  s.measured = {grid({-2e-3, -4e-3}, {1, 1})};
  s.times = {0.01};
  const PivEnsembleObjective o(s);
  measure::Measurements a, b;
  a.frames = {{0.01, grid({-1e-3, -3e-3}, {1, 1})}};
  b.frames = {{0.01, grid({-3e-3, 0.0}, {1, 0})}};
  const TermValue v = o({&a, &b});
  // ensemble: RMS(0, 1 mm) / 4 mm = sqrt(0.5) / 4
  EXPECT_NEAR(v.misfit, std::sqrt(0.5) / 4.0, 1e-12);
  // per seed: a: RMS(1, 1) / 4 = 0.25; b: only node 0 is common, where the lab's largest
  // |w| is 2 mm: 1 / 2 = 0.5
  ASSERT_EQ(v.per_seed.size(), 2u);
  EXPECT_NEAR(v.per_seed[0], 0.25, 1e-12);
  EXPECT_NEAR(v.per_seed[1], 0.5, 1e-12);
  EXPECT_NEAR(v.mean, 0.375, 1e-12);
  EXPECT_EQ(o.frames().times, s.times);
  const measure::DisplacementGrid m = ensemble_mean({&a.frames[0].grid, &b.frames[0].grid});
  EXPECT_NEAR(m.w[0], -2e-3, 1e-15);
  EXPECT_NEAR(m.w[1], -3e-3, 1e-15);
  measure::Measurements none;
  EXPECT_THROW(o({&none}), InputError);  // a run that gathered no frame
}
