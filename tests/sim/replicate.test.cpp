// SPDX-License-Identifier: GPL-3.0-or-later
// replicate_periodic (sim/replicate.hpp): a periodic slab copied along its periodic axis evolves as
// copies of the original. Started from the same state with fresh contacts, every grain of copy 1
// stays one period away from its original (and copy 0 on it) while the gate opens under the
// settled grains; and what cannot be copied is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/error.hpp"
#include "sim/insertion.hpp"
#include "sim/replicate.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {

constexpr double kPeriod = 0.0075;

Simulation slab() {
  Simulation s = make_sim({0.2, 0.4, 0.3}, 2.5e-6, {0, 0, -9.81});
  Domain d;
  d.lo = {-0.021, 0.0, -0.01};
  d.hi = {0.021, kPeriod, 0.04};
  d.periodic = {false, true, false};
  s.set_domain(d);
  s.add_wall(make_plane("left", {-0.02, 0, 0}, {1, 0, 0}, 0));
  s.add_wall(make_plane("right", {0.02, 0, 0}, {-1, 0, 0}, 0));
  Wall floor = make_plate("floor", {0, 0.00375, 0}, {0, 0, 1}, {1, 0, 0}, 0.02, 0.00475, 0);
  floor.has_hole = true;
  floor.hole_half_u = 0.004;
  floor.hole_half_v = 0.00475;
  floor.hole_open_time = 0.026;
  s.add_wall(floor);
  s.add_sink({"below", {-0.021, 0.0, -0.01}, {0.021, kPeriod, -0.004}});
  InsertSpec in;
  in.material = "sand";
  in.sizes = {1.8e-3, 3.0e-3, {}, {}};
  in.region.lo = {-0.02, 0, 0.0};
  in.region.hi = {0.02, kPeriod, 0.03};
  in.count = 120;
  insert_particles(s, in);
  return s;
}

std::map<std::int64_t, Vec3> positions(const World& w) {
  std::map<std::int64_t, Vec3> m;
  for (std::size_t i = 0; i < w.particles.size(); ++i) m[w.particles.id[i]] = w.particles.x[i];
  return m;
}

}  // namespace

TEST(Replicate, CopiesStayOnePeriodApartAsTheGateOpens) {
  Simulation s = slab();
  s.run_steps(10000);  // settling; the gate opens at 26 ms = step 10,400, inside the compared window
  const std::size_t n = s.world().particles.size();
  const std::int64_t first_copy_id = s.world().next_id;
  Simulation one = replicate_periodic(s, 1);  // the original, wrapped, contacts afresh
  Simulation two = replicate_periodic(s, 2);
  ASSERT_EQ(one.world().particles.size(), n);
  ASSERT_EQ(two.world().particles.size(), 2 * n);
  EXPECT_DOUBLE_EQ(two.world().domain.length(1), 2 * kPeriod);
  EXPECT_DOUBLE_EQ(two.world().sinks[0].hi.y, 2 * kPeriod);
  one.run_steps(2000);  // through the gate opening
  two.run_steps(2000);
  const World& a = one.world();
  const World& b = two.world();
  EXPECT_GT(rms_speed(a), 0.01) << "m/s: the grains above the open gate should be moving";
  EXPECT_EQ(b.removed.size(), 2 * a.removed.size());
  const auto pa = positions(a), pb = positions(b);
  EXPECT_EQ(pb.size(), 2 * pa.size());
  // Copy ids follow the originals' slot order at the replication (later sorts move slots, not ids).
  std::vector<std::int64_t> original_ids;
  for (std::size_t i = 0; i < n; ++i) original_ids.push_back(s.world().particles.id[i]);
  double worst = 0.0;
  int compared = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto o = pa.find(original_ids[i]);
    const auto c0 = pb.find(original_ids[i]);
    const auto c1 = pb.find(first_copy_id + static_cast<std::int64_t>(i));
    if (o == pa.end()) {  // drained: so must both copies be
      EXPECT_EQ(c0, pb.end());
      EXPECT_EQ(c1, pb.end());
      continue;
    }
    ASSERT_NE(c0, pb.end());
    ASSERT_NE(c1, pb.end());
    const Vec3 d1 = c1->second - o->second;
    worst = std::max({worst, norm(c0->second - o->second), std::abs(d1.y - kPeriod), std::abs(d1.x), std::abs(d1.z)});
    ++compared;
  }
  EXPECT_GT(compared, 50);
  // Only the order of the force sums differs between the two runs (partners across the seam are
  // other slots): round-off, 1.5e-13 m after these 2,000 steps. Granular flow is chaotic: the same
  // comparison grew to 3.5e-10 m after 4,000 steps and 3.6e-6 m after 6,000 (while measuring
  // this), so a longer window would compare the round-off, not the copies.
  EXPECT_LT(worst, 1e-11) << "m, worst deviation from the original of a copy";
}

TEST(Replicate, RefusesWhatCannotBeCopied) {
  const Simulation base = slab();
  auto refused = [](const Simulation& s, const std::string& why) {
    try {
      replicate_periodic(s, 2);
      ADD_FAILURE() << "replicated, expected a refusal mentioning '" << why << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  {
    Simulation s(base.world());
    s.add_wall(make_plane("front", {0, 0.001, 0}, {0, 1, 0}, 0));
    refused(s, "wall 'front' is not parallel to the periodic axis");
  }
  {
    Simulation s(base.world());
    s.mutable_world().walls[2].half_v = 0.002;
    refused(s, "plate 'floor' does not span the period");
  }
  {
    Simulation s(base.world());
    s.mutable_world().walls[2].hole_half_v = 0.001;
    refused(s, "the hole of plate 'floor' does not span the plate");
  }
  {
    Simulation s(base.world());
    s.mutable_world().domain.periodic = {false, false, false};
    refused(s, "no periodic axis");
  }
}
