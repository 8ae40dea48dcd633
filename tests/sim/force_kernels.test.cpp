// SPDX-License-Identifier: GPL-3.0-or-later
// sim/force_kernels.hpp's per-slot loops (the kicks and the drift, four slots at a time in vector
// registers, two in the SSE2 clone, with a scalar tail) against the velocity-Verlet update written
// as the Vec3 expressions they replace: the same bits for every slot, in every clone this CPU
// runs, for slot ranges of every length mod 4, and the drift's two flags (a slot past the rebuild
// distance, a non-finite slot) wherever that slot falls, in the vector part or the tail. And the
// pairs' pass with its histories prefetched against the pass without: the same bits; the overlap
// pass (pass 1) against the pass written row by row.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "contact/registry.hpp"
#include "core/dispatch.hpp"
#include "sim/force_kernels.hpp"

using namespace demcal;

namespace {

struct Slots {
  std::vector<Vec3> x, v, w, f, t, ref;
  std::vector<double> inv_m, inv_i;
};

Slots random_slots(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
  Slots s;
  for (int i = 0; i < n; ++i) {
    s.x.push_back(vec());
    s.v.push_back(vec());
    s.w.push_back(vec());
    s.f.push_back(1e3 * vec());
    s.t.push_back(1e-2 * vec());
    s.ref.push_back(s.x.back() + 1e-4 * vec());
    s.inv_m.push_back(1.0 / (1e-5 * (1.5 + u(rng))));
    s.inv_i.push_back(1.0 / (1e-11 * (1.5 + u(rng))));
  }
  return s;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

// Simulation::step's update before the kernels, slot by slot; returns the flags as kick_drift does
int reference_kick_drift(Slots& s, int lo, int hi, double dt, double limit2) {
  const double half = 0.5 * dt;
  bool rebuild = false, bad = false;
  for (int i = lo; i < hi; ++i) {
    const Vec3 v = s.v[i] + (half * s.inv_m[i]) * s.f[i];
    s.v[i] = v;
    const Vec3 x = s.x[i] + dt * v;
    s.x[i] = x;
    s.w[i] += (half * s.inv_i[i]) * s.t[i];
    const double d2 = norm2(x - s.ref[i]);
    if (d2 > limit2) rebuild = true;
    if (!(d2 < 1e300)) bad = true;
  }
  return (rebuild ? 1 : 0) | (bad ? 2 : 0);
}

int kernel_kick_drift(Slots& s, int lo, int hi, double dt, double limit2) {
  return forces::kick_drift(s.x.data(), s.v.data(), s.w.data(), s.f.data(), s.t.data(), s.inv_m.data(), s.inv_i.data(),
                            s.ref.data(), lo, hi, dt, limit2);
}

std::vector<Isa> clones_here() {
  std::vector<Isa> v;
  for (const Isa i : kAllIsas)
    if (cpu_runs(i)) v.push_back(i);
  if (v.empty()) v.push_back(kernel_isa_level());  // a build without clones: its one version
  return v;
}

struct IsaScope {
  Isa was = kernel_isa_level();
  ~IsaScope() {
    if (cpu_runs(was)) use_kernel_isa(was);
  }
};

void use(Isa i) {
  if (cpu_runs(i)) use_kernel_isa(i);
}

}  // namespace

TEST(ForceKernels, KickAndDriftGiveTheVec3UpdatesBitsInEveryCloneAndEveryTail) {
  IsaScope scope;
  const double dt = 2.9e-6;
  for (const Isa isa : clones_here()) {
    use(isa);
    for (int lo : {0, 1, 3})
      for (int len = 0; len <= 13; ++len) {
        Slots a = random_slots(20, 7u + static_cast<unsigned>(len)), b = a;
        const int hi = lo + len;
        const int fa = reference_kick_drift(a, lo, hi, dt, 1.0);
        const int fb = kernel_kick_drift(b, lo, hi, dt, 1.0);
        EXPECT_EQ(fa, fb) << isa_name(isa) << " lo " << lo << " len " << len;
        EXPECT_TRUE(same_bits(a.x, b.x) && same_bits(a.v, b.v) && same_bits(a.w, b.w))
            << isa_name(isa) << " lo " << lo << " len " << len;
        // the slots outside [lo, hi) are left as they were
        const Slots c = random_slots(20, 7u + static_cast<unsigned>(len));
        for (int i = 0; i < 20; ++i) {
          if (i < lo || i >= hi) {
            EXPECT_TRUE(b.x[i].x == c.x[i].x && b.v[i].z == c.v[i].z) << i;
          }
        }
      }
  }
}

TEST(ForceKernels, TheDriftFlagsTheSlotThatMovedTooFarOrLeftTheFiniteNumbersWhereverItIs) {
  IsaScope scope;
  const double dt = 2.9e-6;
  const double limit2 = 1e-6;  // 1 mm
  for (const Isa isa : clones_here()) {
    use(isa);
    for (int slot = 0; slot < 11; ++slot) {  // 11 slots: two blocks of four, a tail of three
      Slots s = random_slots(11, 3u);
      s.ref = s.x;  // nothing has moved: no flag
      Slots quiet = s;
      EXPECT_EQ(kernel_kick_drift(quiet, 0, 11, dt, limit2), 0) << isa_name(isa);
      // one slot 2 mm from its reference along y or z only: its x, y and z must all enter the sum
      for (int axis = 0; axis < 3; ++axis) {
        Slots far = s;
        (axis == 0 ? far.ref[slot].x : axis == 1 ? far.ref[slot].y : far.ref[slot].z) += 2e-3;
        EXPECT_EQ(kernel_kick_drift(far, 0, 11, dt, limit2), 1)
            << isa_name(isa) << " slot " << slot << " axis " << axis;
      }
      Slots nan = s;
      nan.f[slot].z = std::numeric_limits<double>::quiet_NaN();
      EXPECT_EQ(kernel_kick_drift(nan, 0, 11, dt, limit2) & 2, 2) << isa_name(isa) << " slot " << slot;
      Slots inf = s;
      inf.v[slot].x = std::numeric_limits<double>::infinity();
      EXPECT_EQ(kernel_kick_drift(inf, 0, 11, dt, limit2) & 2, 2) << isa_name(isa) << " slot " << slot;
    }
  }
}

TEST(ForceKernels, TheHalfKickGivesTheVec3UpdatesBitsInEveryClone) {
  IsaScope scope;
  const double h = 1.46e-6;
  for (const Isa isa : clones_here()) {
    use(isa);
    for (int len = 0; len <= 9; ++len) {
      Slots a = random_slots(12, 11u + static_cast<unsigned>(len)), b = a;
      for (int i = 2; i < 2 + len; ++i) {
        a.v[i] += (h * a.inv_m[i]) * a.f[i];
        a.w[i] += (h * a.inv_i[i]) * a.t[i];
      }
      forces::half_kick(b.v.data(), b.w.data(), b.f.data(), b.t.data(), b.inv_m.data(), b.inv_i.data(), 2, 2 + len, h);
      EXPECT_TRUE(same_bits(a.v, b.v) && same_bits(a.w, b.w)) << isa_name(isa) << " len " << len;
    }
  }
}

// Pass 1 (one loop over the pairs of the rows [lo, hi), each pair's row from PairList::row)
// against the pass written row by row: the same list (pair index, last pass's flag) and the same
// new flags, in every clone, for ranges that start and end anywhere, with empty rows among them
// (every third slot has no partner), with and without periodic shifts.
TEST(ForceKernels, TheOverlapPassListsEveryRowsTouchingPairsInOrder) {
  IsaScope scope;
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 120;
  std::vector<Vec3> x(n), v(n), w(n), f(n), t(n);
  std::vector<double> radius(n), mass(n, 1.0);
  std::vector<int> material(n, 0);
  for (int i = 0; i < n; ++i) x[i] = {3e-3 * u(rng), 3e-3 * u(rng), 3e-3 * u(rng)}, radius[i] = 4e-4 * (1 + u(rng));
  std::vector<int> offset{0}, partner, row;
  for (int i = 0; i < n; ++i) {
    if (i % 3 != 2)
      for (int j = i + 1; j < n; ++j)
        if (norm(x[i] - x[j]) < 1.3 * (radius[i] + radius[j])) partner.push_back(j), row.push_back(i);
    offset.push_back(static_cast<int>(partner.size()));
  }
  const std::size_t pairs = partner.size();
  ASSERT_GT(pairs, 200u);
  std::vector<Vec3> shift(pairs);
  std::vector<std::uint8_t> flag0(pairs);
  for (std::size_t k = 0; k < pairs; ++k)
    shift[k] = 2e-4 * Vec3{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}, flag0[k] = u(rng) < 0.5;
  const forces::ParticleArrays pa{x.data(),    v.data(),        w.data(), radius.data(),
                                  mass.data(), material.data(), f.data(), t.data()};
  for (const Isa isa : clones_here()) {
    use(isa);
    for (const bool periodic : {false, true})
      for (const auto& [lo, hi] : std::vector<std::pair<int, int>>{{0, n}, {2, 3}, {5, 71}, {71, n}, {40, 40}}) {
        // the reference, row by row
        std::vector<std::uint8_t> ref_flag = flag0;
        std::vector<int> ref;
        for (int i = lo; i < hi; ++i)
          for (int k = offset[i]; k < offset[i + 1]; ++k) {
            Vec3 d = x[i] - x[partner[k]];
            if (periodic) d += shift[k];
            const double rs = radius[i] + radius[partner[k]];
            const bool now = norm2(d) < rs * rs;
            if (now) ref.push_back(2 * k + ref_flag[k]);
            ref_flag[k] = now;
          }
        std::vector<std::uint8_t> flag = flag0;
        const forces::PairArrays la{offset.data(), partner.data(), row.data(), periodic ? shift.data() : nullptr,
                                    flag.data(),   nullptr,        false};
        std::vector<int> list(pairs + 1);
        const int m = forces::pair_overlaps(la, pa, lo, hi, list.data());
        list.resize(m);
        EXPECT_EQ(list, ref) << isa_name(isa) << " periodic " << periodic << " [" << lo << ", " << hi << ")";
        EXPECT_EQ(flag, ref_flag) << isa_name(isa) << " periodic " << periodic << " [" << lo << ", " << hi << ")";
      }
  }
}

// A small overlapping cloud's pair pass (pass 1, then the blocks), the touching pairs' histories
// set, with and without the histories' prefetch: the same forces, torques and histories, bit for
// bit, in every clone. The cloud is dense enough for more touching pairs than the prefetch's
// distance and than one block.
TEST(ForceKernels, ThePairPassGivesTheSameBitsWithTheHistoriesPrefetched) {
  IsaScope scope;
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 400;
  std::vector<Vec3> x(n), v(n), w(n);
  std::vector<double> radius(n), mass(n);
  std::vector<int> material(n, 0);
  for (int i = 0; i < n; ++i) {
    x[i] = {6e-3 * u(rng), 6e-3 * u(rng), 6e-3 * u(rng)};
    v[i] = {0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5)};
    w[i] = {10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5)};
    radius[i] = 4e-4 * (1.0 + 0.2 * u(rng));
    mass[i] = 2650 * 4.18879 * radius[i] * radius[i] * radius[i];
  }
  std::vector<int> offset{0}, partner, row;  // every pair within 1.5 radius sums, i < j
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j)
      if (norm(x[i] - x[j]) < 1.5 * (radius[i] + radius[j])) partner.push_back(j), row.push_back(i);
    offset.push_back(static_cast<int>(partner.size()));
  }
  const std::size_t pairs = partner.size();
  std::vector<std::uint8_t> touching0(pairs);
  std::vector<ContactHistory> history0(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    touching0[k] = u(rng) < 0.7;  // most touched at the last pass: their springs are carried
    history0[k] = {{1e-6 * u(rng), -1e-6 * u(rng), 1e-6 * u(rng)}, {1e-7 * u(rng), 1e-7 * u(rng), -1e-7 * u(rng)}};
  }
  const Material sand{"sand", 3e8, 0.3, 2650};
  Interaction in;
  in.restitution = 0.2, in.friction = 0.4, in.rolling_friction = 0.3;
  const PairLaw law = make_pair_law(sand, sand, in);
  const ContactModel& model = default_contact_model();
  const forces::Laws laws{&law, 1, 2.9e-6, 0.5, model.batch, model.law_batch};
  struct Out {
    std::vector<Vec3> f, t;
    std::vector<ContactHistory> h;
    int touching;
  };
  auto pass = [&](bool prefetch) {
    Out o{std::vector<Vec3>(n), std::vector<Vec3>(n), history0, 0};
    std::vector<std::uint8_t> touching = touching0;
    const forces::PairArrays la{offset.data(),   partner.data(), row.data(), nullptr,
                                touching.data(), o.h.data(),     prefetch};
    const forces::ParticleArrays pa{x.data(),    v.data(),        w.data(),   radius.data(),
                                    mass.data(), material.data(), o.f.data(), o.t.data()};
    std::vector<int> list(pairs);
    o.touching = forces::pair_overlaps(la, pa, 0, n, list.data());
    auto batch = std::make_unique<ContactBatch>();
    std::vector<forces::Queued> queue;
    forces::Worst worst;
    forces::pair_contacts(la, pa, laws, list.data(), o.touching, n, *batch, queue, worst);
    return o;
  };
  for (const Isa isa : clones_here()) {
    use(isa);
    const Out a = pass(false), b = pass(true);
    ASSERT_GT(a.touching, ContactBatch::kSize + 16) << "too few touching pairs to reach the prefetch";
    EXPECT_TRUE(same_bits(a.f, b.f) && same_bits(a.t, b.t)) << isa_name(isa);
    EXPECT_EQ(std::memcmp(a.h.data(), b.h.data(), pairs * sizeof(ContactHistory)), 0) << isa_name(isa);
    double total = 0.0;
    for (const Vec3& f : a.f) total += norm(f);
    EXPECT_GT(total, 0.0) << "no forces: the pass did nothing";
  }
}

// The walls' pass (the touch test, the geometry, the law and the force and torque in lanes, the
// scatter) against the per-contact path it replaces, contact by contact: wall_touch, wall_geometry,
// the model's evaluate_contact, the force and the lever arm's torque on i. The same forces, torques,
// histories and flags, bit for bit, for every law and every clone, on a moving plane (its own touch
// test), a cylinder and a plate (wall_touch's), more contacts than one block, some of them new.
TEST(ForceKernels, TheWallPassGivesThePerContactPathsBitsForEveryLawAndClone) {
  IsaScope scope;
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 300;
  std::vector<Vec3> x(n), v(n), w(n);
  std::vector<double> radius(n), mass(n);
  std::vector<int> material(n, 0);
  for (int i = 0; i < n; ++i) {
    radius[i] = 4e-4 * (1.0 + 0.2 * u(rng));
    // within a radius of z = 0 (the plane and the plate) and of the cylinder's side (r = 5 mm)
    const double phi = 6.283185307179586 * u(rng), rho = 5e-3 - radius[i] * (1.3 * u(rng) - 0.2);
    x[i] = {rho * std::cos(phi), rho * std::sin(phi), radius[i] * (1.3 * u(rng) - 0.2) + 1e-5};
    v[i] = {0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5)};
    w[i] = {10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5)};
    mass[i] = 2650 * 4.18879 * radius[i] * radius[i] * radius[i];
  }
  const Wall walls[] = {make_plane("floor", {0, 0, 0}, {0, 0, 1}, 0),
                        make_cylinder("tube", {0, 0, -1e-3}, {0, 0, 1}, 5e-3, 2e-2, 0),
                        make_plate("plate", {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 6e-3, 6e-3, 0)};
  const Material sand{"sand", 3e8, 0.3, 2650};
  std::vector<int> cand(n);
  for (int i = 0; i < n; ++i) cand[i] = i;
  for (const ContactModel& model : contact_models()) {
    Interaction in{.restitution = 0.2, .friction = 0.4, .rolling_friction = model.name == "hooke_history" ? 0.0 : 0.3};
    if (model.name == "hooke_history") in.normal_stiffness = 2e4;
    const PairLaw law = make_pair_law(sand, sand, in);
    const double dt = 2.9e-6;
    const forces::Laws laws{&law, 1, dt, 0.5, model.batch, model.law_batch};
    for (const Wall& wall : walls) {
      const Vec3 offset{1e-5, -2e-5, 3e-6}, velocity{0.01, -0.02, 0.05};
      std::vector<std::uint8_t> touching0(n);
      std::vector<ContactHistory> history0(n);
      for (int i = 0; i < n; ++i) {
        touching0[i] = u(rng) < 0.7;  // most touched at the last pass: their springs are carried
        history0[i] = {{1e-6 * u(rng), -1e-6 * u(rng), 1e-6 * u(rng)}, {1e-7 * u(rng), 1e-7 * u(rng), -1e-7 * u(rng)}};
      }
      // the per-contact path
      std::vector<Vec3> f_ref(n), t_ref(n);
      std::vector<ContactHistory> h_ref = history0;
      std::vector<std::uint8_t> touch_ref = touching0;
      int contacts_ref = 0;
      for (int i = 0; i < n; ++i) {
        const WallTouch tw = wall_touch(wall, offset, false, x[i], radius[i]);
        const bool now = tw.overlap > 0.0;
        if (now) {
          ContactHistory h = touch_ref[i] ? h_ref[i] : ContactHistory{};
          const ContactGeometry g = wall_geometry(tw.n, tw.overlap, radius[i], mass[i], v[i], w[i], velocity);
          const ContactResult r = model.contact(g, law, dt, h);
          h_ref[i] = h;
          f_ref[i] += r.force_i;
          t_ref[i] -= lever_arm(radius[i], tw.overlap) * cross(tw.n, r.tangential) + r.rolling;
          ++contacts_ref;
        }
        touch_ref[i] = now;
      }
      ASSERT_GT(contacts_ref, LawBatch::kSize) << wall.name << ": fewer contacts than a block";
      for (const Isa isa : clones_here()) {
        use(isa);
        std::vector<Vec3> f(n), t(n);
        std::vector<ContactHistory> h = history0;
        std::vector<std::uint8_t> touching = touching0;
        const forces::ParticleArrays pa{x.data(),    v.data(),        w.data(), radius.data(),
                                        mass.data(), material.data(), f.data(), t.data()};
        const forces::WallState ws{&wall, 0, offset, velocity, false, h.data(), touching.data()};
        std::vector<int> list(n);
        std::vector<WallTouch> touches(n);
        auto batch = std::make_unique<LawBatch>();
        for (int c = 0; c < LawBatch::kSize; ++c) batch->set_law(c, law);
        forces::Worst worst;
        const int contacts =
            forces::wall_contacts(ws, pa, laws, cand.data(), 0, n, list.data(), touches.data(), *batch, worst);
        const std::string where = model.name + ", " + wall.name + ", " + isa_name(isa);
        EXPECT_EQ(contacts, contacts_ref) << where;
        EXPECT_TRUE(same_bits(f, f_ref) && same_bits(t, t_ref)) << where;
        EXPECT_EQ(std::memcmp(h.data(), h_ref.data(), n * sizeof(ContactHistory)), 0) << where;
        EXPECT_EQ(touching, touch_ref) << where;
      }
    }
  }
}

// The pairs' pass (its gather W contacts at a time in vector registers) against the gather it
// replaced, one contact at a time into the same block, the same law and the same scatter: the same
// forces, torques and histories, bit for bit, in every clone, with and without periodic shifts,
// with one material and with three (a law per lane), with carried and new contacts, for touching
// counts that leave every tail of a group.
TEST(ForceKernels, ThePairPassGivesTheOneContactGathersBitsInEveryClone) {
  IsaScope scope;
  std::mt19937_64 rng(37);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Material sand{"sand", 3e8, 0.3, 2650}, glass{"glass", 6e10, 0.22, 2500};
  const Interaction in{.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.3};
  const PairLaw table[4] = {make_pair_law(sand, sand, in), make_pair_law(sand, glass, in),
                            make_pair_law(sand, glass, in), make_pair_law(glass, glass, in)};
  const ContactModel& model = default_contact_model();
  std::set<int> tails;  // the touching counts mod 4: every tail of a group of 4 (and of 2) met
  int most = 0;
  for (const int n : {97, 150, 203, 260}) {
    std::vector<Vec3> x(n), v(n), w(n);
    std::vector<double> radius(n), mass(n);
    std::vector<int> material(n);
    for (int i = 0; i < n; ++i) {
      x[i] = {5e-3 * u(rng), 5e-3 * u(rng), 5e-3 * u(rng)};
      v[i] = {0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5)};
      w[i] = {10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5)};
      radius[i] = 4e-4 * (1.0 + 0.2 * u(rng));
      mass[i] = 2650 * 4.18879 * radius[i] * radius[i] * radius[i];
      material[i] = u(rng) < 0.5 ? 0 : 1;
    }
    std::vector<int> offset{0}, partner, row;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j)
        if (norm(x[i] - x[j]) < 1.5 * (radius[i] + radius[j])) partner.push_back(j), row.push_back(i);
      offset.push_back(static_cast<int>(partner.size()));
    }
    const std::size_t pairs = partner.size();
    std::vector<std::uint8_t> touching0(pairs);
    std::vector<ContactHistory> history0(pairs);
    std::vector<Vec3> shift(pairs);
    for (std::size_t k = 0; k < pairs; ++k) {
      touching0[k] = u(rng) < 0.7;
      history0[k] = {{1e-6 * u(rng), -1e-6 * u(rng), 1e-6 * u(rng)}, {1e-7 * u(rng), 1e-7 * u(rng), -1e-7 * u(rng)}};
      shift[k] = 1e-5 * Vec3{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
    }
    for (const bool periodic : {false, true})
      for (const int nmat : {1, 2}) {
        const forces::Laws laws{table, nmat, 2.9e-6, 0.5, model.batch, model.law_batch};
        struct Out {
          std::vector<Vec3> f, t;
          std::vector<ContactHistory> h;
        };
        std::vector<int> list(pairs);
        auto setup = [&](Out& o, std::vector<std::uint8_t>& touching, forces::PairArrays& la,
                         forces::ParticleArrays& pa) {
          o = {std::vector<Vec3>(n), std::vector<Vec3>(n), history0};
          touching = touching0;
          la = {offset.data(),   partner.data(), row.data(), periodic ? shift.data() : nullptr,
                touching.data(), o.h.data(),     false};
          pa = {x.data(), v.data(), w.data(), radius.data(), mass.data(), material.data(), o.f.data(), o.t.data()};
          return forces::pair_overlaps(la, pa, 0, n, list.data());
        };
        for (const Isa isa : clones_here()) {
          use(isa);
          Out a, b;
          std::vector<std::uint8_t> ta, tb;
          forces::PairArrays la, lb;
          forces::ParticleArrays pa, pb;
          const int m = setup(a, ta, la, pa);
          auto batch = std::make_unique<ContactBatch>();
          std::vector<forces::Queued> queue;
          forces::Worst worst;
          forces::pair_contacts(la, pa, laws, list.data(), m, n, *batch, queue, worst);
          // the reference: each contact gathered on its own, as before the grouped gather
          ASSERT_EQ(setup(b, tb, lb, pb), m);
          ContactBatch& B = *batch;
          for (int b0 = 0; b0 < m; b0 += ContactBatch::kSize) {
            const int nb = std::min(ContactBatch::kSize, m - b0);
            for (int c = 0; c < nb; ++c) {
              const int e = list[b0 + c], k = e >> 1, i = row[k], j = partner[k];
              Vec3 d = x[i] - x[j];
              if (periodic) d += shift[k];
              const Vec3 vr = v[i] - v[j];
              B.dx[c] = d.x, B.dy[c] = d.y, B.dz[c] = d.z;
              B.ri[c] = radius[i], B.rj[c] = radius[j], B.mi[c] = mass[i], B.mj[c] = mass[j];
              B.vx[c] = vr.x, B.vy[c] = vr.y, B.vz[c] = vr.z;
              B.wix[c] = w[i].x, B.wiy[c] = w[i].y, B.wiz[c] = w[i].z;
              B.wjx[c] = w[j].x, B.wjy[c] = w[j].y, B.wjz[c] = w[j].z;
              B.set_law(c, table[nmat == 1 ? 0 : material[i] * nmat + material[j]]);
              const ContactHistory h = (e & 1) ? b.h[k] : ContactHistory{};
              B.sx[c] = h.spring.x, B.sy[c] = h.spring.y, B.sz[c] = h.spring.z;
              B.mx[c] = h.rolling_torque.x, B.my[c] = h.rolling_torque.y, B.mz[c] = h.rolling_torque.z;
            }
            model.batch(B, nb, laws.dt);
            for (int c = 0; c < nb; ++c) {
              const int k = list[b0 + c] >> 1, i = row[k], j = partner[k];
              b.h[k] = {{B.sx[c], B.sy[c], B.sz[c]}, {B.mx[c], B.my[c], B.mz[c]}};
              const Vec3 f{B.fx[c], B.fy[c], B.fz[c]};
              b.f[i] += f;
              b.t[i] += Vec3{B.tix[c], B.tiy[c], B.tiz[c]};
              b.f[j] -= f;
              b.t[j] += Vec3{B.tjx[c], B.tjy[c], B.tjz[c]};
            }
          }
          const std::string where = std::string(isa_name(isa)) + ", n " + std::to_string(n) + ", " + std::to_string(m) +
                                    " touching, periodic " + std::to_string(periodic) + ", materials " +
                                    std::to_string(nmat);
          tails.insert(m % 4);
          most = std::max(most, m);
          EXPECT_TRUE(same_bits(a.f, b.f) && same_bits(a.t, b.t)) << where;
          EXPECT_EQ(std::memcmp(a.h.data(), b.h.data(), pairs * sizeof(ContactHistory)), 0) << where;
        }
      }
  }
  EXPECT_EQ(tails.size(), 4u) << "a tail of the grouped gather not met";
  EXPECT_GT(most, ContactBatch::kSize) << "no pass of more than one block";
}
