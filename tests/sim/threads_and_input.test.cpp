// SPDX-License-Identifier: GPL-3.0-or-later
// Same physics on 1 and 2 threads; bad input rejected with the stated messages; insertion.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "sim/insertion.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {

// 600 spheres poured into a small box: a dense, many-contact scene.
Simulation pour(int threads) {
  Simulation s = make_sim({0.2, 0.4, 0.3}, 0.0, {0, 0, -9.81}, 0.05);
  auto st = s.world().settings;
  st.dt = 0.0;
  st.threads = threads;
  st.sort_every = 5;
  s.set_settings(st);
  for (Wall& w : make_box("box", {-0.02, -0.02, -0.05}, {0.02, 0.02, 0.05}, 0, true)) s.add_wall(w);
  InsertSpec in;
  in.material = "sand";
  in.sizes = {1.8e-3, 3.0e-3, {}, {}};
  in.region.lo = {-0.02, -0.02, -0.05};
  in.region.hi = {0.02, 0.02, -0.01};
  in.count = 600;
  s.mutable_world().rng.seed(99);
  insert_particles(s, in);
  return s;
}

struct Stats {
  double mean_z;
  long contacts;
};

}  // namespace

TEST(Threads, OneAndTwoThreadsGiveTheSamePhysics) {
  Simulation a = pour(1), b = pour(2);
  // Short horizon: trajectories agree to round-off amplification only.
  a.run_steps(2000);
  b.run_steps(2000);
  ASSERT_EQ(b.threads(), 2);
  auto by_id = [](const Simulation& s) {
    std::vector<Vec3> x(s.world().next_id);
    for (std::size_t i = 0; i < s.world().particles.size(); ++i)
      x[s.world().particles.id[i]] = s.world().particles.x[i];
    return x;
  };
  auto xa = by_id(a), xb = by_id(b);
  double worst = 0;
  for (std::size_t k = 0; k < xa.size(); ++k) worst = std::max(worst, norm(xa[k] - xb[k]));
  EXPECT_LT(worst, 1e-9);  // metres, after 2,000 steps of a collapsing pile
  // Long horizon: chaotic, so compare the statistics of the settled pile.
  a.run_for(0.15);
  b.run_for(0.15);
  auto stats = [](const Simulation& s) {
    double z = 0;
    for (const auto& x : s.world().particles.x) z += x.z;
    return Stats{z / s.world().particles.size(), static_cast<long>(s.contact_count())};
  };
  const Stats sa = stats(a), sb = stats(b);
  EXPECT_NEAR(sa.mean_z, sb.mean_z, 2e-4);  // 0.2 mm on a ~ 5 mm mean height above the floor
  EXPECT_NEAR(double(sa.contacts) / sb.contacts, 1.0, 0.05);
}

TEST(Threads, TwoThreadRunsAreBitReproducible) {
  Simulation a = pour(2), b = pour(2);
  a.run_steps(3000);
  b.run_steps(3000);
  const auto& pa = a.world().particles;
  const auto& pb = b.world().particles;
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa.x[i].x, pb.x[i].x);
    ASSERT_EQ(pa.omega[i].z, pb.omega[i].z);
  }
}

TEST(Threads, ThreadCountCanChangeBetweenSteps) {
  Simulation a = pour(1);
  a.run_steps(500);
  auto st = a.world().settings;
  st.threads = 2;
  a.set_settings(st);
  a.run_steps(500);
  EXPECT_EQ(a.threads(), 2);
  st.threads = 1;
  a.set_settings(st);
  a.run_steps(500);
  EXPECT_EQ(a.threads(), 1);
  EXPECT_EQ(a.world().step, 1500);
}

// `demcal bench --skin`: a skin set before the first step is the skin the state was made with, bit
// for bit; set on a running state, the next step rebuilds with it (fewer candidate pairs for a
// smaller skin) and the motion is the same to round-off.
TEST(Skin, SetSkinRebuildsTheListsAsIfTheStateWereMadeWithIt) {
  const double small = 2e-4;  // m, against the default 0.5 R_max = 7.5e-4 m
  Simulation made = pour(1);
  auto st = made.world().settings;
  st.skin = small;
  made.set_settings(st);
  Simulation set = pour(1);
  set.set_skin(small);
  made.run_steps(300);
  set.run_steps(300);
  EXPECT_EQ(set.world().skin, small);
  for (std::size_t i = 0; i < made.world().particles.size(); ++i) {
    ASSERT_EQ(made.world().particles.x[i].x, set.world().particles.x[i].x);
    ASSERT_EQ(made.world().particles.omega[i].y, set.world().particles.omega[i].y);
  }

  Simulation a = pour(1);
  a.run_steps(300);
  Simulation b(a.world());
  b.set_skin(small);
  a.step();
  b.step();
  EXPECT_LT(b.world().pairs.pairs(), 0.9 * a.world().pairs.pairs());
  EXPECT_GT(b.world().rebuilds, a.world().rebuilds);  // rebuilt at once
  a.run_steps(300);
  b.run_steps(300);
  // by id: the slots' spatial sort falls at other rebuilds
  std::vector<Vec3> xa(a.world().next_id);
  for (std::size_t i = 0; i < a.world().particles.size(); ++i) xa[a.world().particles.id[i]] = a.world().particles.x[i];
  double worst = 0;
  for (std::size_t i = 0; i < b.world().particles.size(); ++i)
    worst = std::max(worst, norm(xa[b.world().particles.id[i]] - b.world().particles.x[i]));
  EXPECT_LT(worst, 1e-9);  // metres: the lists' order differs, the contacts do not
}

namespace {

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(BadInput, ASkinThatIsNotAPositiveNumber) {
  Simulation s = pour(1);
  for (double bad : {0.0, -1e-4, std::nan("")})
    EXPECT_TRUE(contains(error_of([&] { s.set_skin(bad); }), "neighbour 'skin'")) << bad;
}

TEST(BadInput, NegativeRadius) {
  Simulation s = make_sim({}, 1e-6);
  const auto msg = error_of([&] { s.add_particles({{{0, 0, 0}, -1e-3, 0}}); });
  EXPECT_TRUE(contains(msg, "radius -0.001 m must be a finite number > 0")) << msg;
}

TEST(BadInput, OverlappingParticles) {
  Simulation s = make_sim({}, 1e-6);
  s.add_particles({{{0, 0, 0}, 1e-3, 0}});
  const auto msg = error_of([&] { s.add_particles({{{0.0005, 0, 0}, 1e-3, 0}}); });
  EXPECT_TRUE(contains(msg, "overlapping particles: existing particle id 0 and new particle 0 overlap by 150 %"))
      << msg;
}

TEST(BadInput, TooLargeATimeStep) {
  Simulation s = make_sim({}, 1e-4);  // 5 Rayleigh times of a 1.2 mm sphere
  s.add_particles({{{0, 0, 0}, 1.2e-3, 0}});
  const auto msg = error_of([&] { s.step(); });
  EXPECT_TRUE(contains(msg, "time step 0.0001 s is 5.123 of the Rayleigh time 1.952e-05 s")) << msg;
  EXPECT_TRUE(contains(msg, "the limit is 0.5")) << msg;
}

TEST(BadInput, UnknownMaterialAndMissingInteraction) {
  Simulation s = make_sim({}, 1e-6);
  EXPECT_EQ(error_of([&] { s.material_index("glass"); }), "unknown material 'glass' (defined: sand)");
  const MaterialId steel = s.add_material({"steel", 2e11, 0.3, 7800});
  s.add_wall(make_plane("floor", {0, 0, -0.01}, {0, 0, 1}, steel.index));
  s.add_particles({{{0, 0, 0}, 1e-3, 0}});
  const auto msg = error_of([&] { s.step(); });
  EXPECT_TRUE(contains(msg, "no interaction is defined for materials 'sand' and 'steel'")) << msg;
}

TEST(Stability, ExplosionStopsWithStepParticlesAndCause) {
  // Two spheres driven into each other at 50 m/s with a soft material and a large step.
  Simulation s = make_sim({0.9, 0.4, 0.0}, 9e-6);
  s.add_particles({{{-1.2e-3, 0, 0}, 1.2e-3, 0, {25, 0, 0}}, {{1.25e-3, 0, 0}, 1.2e-3, 0, {-25, 0, 0}}});
  try {
    s.run_steps(100);
    FAIL() << "no error";
  } catch (const SimulationError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(contains(m, "unstable at step")) << m;
    EXPECT_TRUE(contains(m, "particle id 0") || contains(m, "particle id 1")) << m;
    EXPECT_TRUE(contains(m, "time step")) << m;
    EXPECT_GT(e.step(), 0);
  }
}

// The pair pass screens for the overlap limit in single precision, a hair below the limit, and
// forms the exact ratio only for a flagged pair: a ratio a ten-millionth or a billionth past the
// limit stops the run, one at it or a ten-millionth under it does not (as when every lane
// divided). This overlap rounds down in single precision by 2.5e-8 of itself, more than the
// billionth: a screen at the limit itself would let that pair through.
TEST(Stability, TheOverlapLimitHoldsExactlyThroughThePairScreen) {
  const double R = 1e-3, gap = 2 * R - 0.05 * R;
  const double overlap = (R + R) - std::sqrt(gap * gap), ratio = overlap / R;  // as the lanes form it
  ASSERT_LT(static_cast<float>(overlap), overlap * (1.0 - 1e-9));
  for (const double f : {1.0 - 1e-7, 1.0 - 1e-9, 1.0, 1.0 + 1e-7}) {
    Simulation s = make_sim({}, 1e-9);
    auto st = s.world().settings;
    st.max_overlap_fraction = 0.06;  // the placement check passes
    s.set_settings(st);
    s.add_particles({{{0, 0, 0}, R, 0}, {{gap, 0, 0}, R, 0}});
    st.max_overlap_fraction = ratio * f;
    s.set_settings(st);
    std::string msg = "(no error)";
    try {
      s.step();
    } catch (const SimulationError& e) {
      msg = e.what();
    }
    if (f < 1.0)
      EXPECT_TRUE(contains(msg, "overlaps particle id")) << "limit " << f << " of the ratio: " << msg;
    else
      EXPECT_EQ(msg, "(no error)") << "limit " << f << " of the ratio";
  }
}

// Spheres placed inside a wall stop at step 0 naming the wall and the placement (issue 30 item 21:
// "Likely cause: the time step", which sent the user to the wrong input).
TEST(Stability, SpheresPlacedInsideAWallAreTheStartingStateNotTheTimeStep) {
  Simulation s = make_sim({}, 1e-6);
  s.add_wall(make_plane("lid", {0, 0, 0.01}, {0, 0, 1}, 0));  // its normal points up: the sphere is behind it
  s.add_particles({{{0, 0, 0}, 1e-3, 0}});
  std::string msg = "(no error)";
  try {
    s.step();
  } catch (const SimulationError& e) {
    msg = e.what();
  }
  EXPECT_TRUE(contains(msg, "unstable at step 0")) << msg;
  EXPECT_TRUE(contains(msg, "the particles were placed inside wall 'lid'")) << msg;
  EXPECT_FALSE(contains(msg, "Likely cause: the time step")) << msg;
}

TEST(Insertion, PlacesTheRequestedCountWithoutOverlapInsideTheRegion) {
  Simulation s = make_sim({}, 0.0, {0, 0, 0}, 0.05);
  InsertSpec in;
  in.material = "sand";
  in.sizes = {1.8e-3, 3.0e-3, {}, {}};
  in.region.lo = {-0.04, -0.004, 0};
  in.region.hi = {0.04, 0.004, 0.045};
  in.count = 800;
  const InsertReport r = insert_particles(s, in);
  EXPECT_EQ(r.placed, 800);
  const auto& P = s.world().particles;
  double mean_d = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    mean_d += 2 * P.radius[i] / P.size();
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(P.x[i][a] - P.radius[i], in.region.lo[a] - 1e-15);
      EXPECT_LE(P.x[i][a] + P.radius[i], in.region.hi[a] + 1e-15);
    }
    for (std::size_t j = i + 1; j < P.size(); ++j) ASSERT_GE(norm(P.x[i] - P.x[j]), P.radius[i] + P.radius[j]);
  }
  EXPECT_NEAR(mean_d, 2.4e-3, 0.03e-3);  // uniform in [1.8, 3.0] mm: 3 standard errors
  // Asking for far more than fits says so.
  in.count = 100000;
  const auto msg = error_of([&] { insert_particles(s, in); });
  EXPECT_TRUE(contains(msg, "placed only")) << msg;
}

TEST(Insertion, SizeTableByMassFraction) {
  // Two sizes with equal mass fractions: number ratio (d2/d1)^3 = 8 for d = 1 and 2 mm.
  SizeDistribution d;
  d.table_diameter = {1e-3, 2e-3};
  d.table_mass_fraction = {0.5, 0.5};
  d.validate("test");
  std::mt19937_64 rng(1);
  int small = 0;
  const int n = 90000;
  for (int k = 0; k < n; ++k) small += d.sample(rng) < 1.5e-3;
  EXPECT_NEAR(double(small) / n, 8.0 / 9.0, 0.005);
}

// Issue 30 item 17: a lifting cylinder at `scale = 1e-3` asked for about 1e13 grains and grew until
// the kernel killed it. Insertion estimates the spheres it may take (the solid volume over the
// smallest sphere's) and their memory (about 4 KiB each) before drawing any, and refuses what the
// machine cannot hold, naming the count; at once, with nothing added.
TEST(Insertion, ACountTheMachineCannotHoldIsRefusedBeforeAnySphereIsDrawn) {
  Simulation s = make_sim({}, 0.0, {0, 0, 0}, 0.05);
  InsertSpec in;
  in.material = "sand";
  in.sizes = {0.6e-6, 1.0e-6, {}, {}};  // the 0.6-1.0 mm sand x 1e-3
  in.region.lo = {-0.015, -0.015, 0};
  in.region.hi = {0.015, 0.015, 0.03};
  in.solid_volume = 1.2e-5;  // a 30 mm cylinder's fill: ~1e14 spheres of 0.6 um at most
  try {
    insert_particles(s, in);
    FAIL() << "inserted";
  } catch (const demcal::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("insert 'sand' needs about"), std::string::npos) << m;
    EXPECT_NE(m.find("spheres"), std::string::npos) << m;
    EXPECT_NE(m.find("this machine has available"), std::string::npos) << m;
  }
  EXPECT_EQ(s.world().particles.size(), 0u);
}
