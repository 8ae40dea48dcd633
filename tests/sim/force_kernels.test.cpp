// SPDX-License-Identifier: GPL-3.0-or-later
// sim/force_kernels.hpp's per-slot loops (the kicks and the drift, four slots at a time in vector
// registers, two in the SSE2 clone, with a scalar tail) against the velocity-Verlet update written
// as the Vec3 expressions they replace: the same bits for every slot, in every clone this CPU
// runs, for slot ranges of every length mod 4, and the drift's two flags (a slot past the rebuild
// distance, a non-finite slot) wherever that slot falls, in the vector part or the tail. And the
// pairs' pass with its histories prefetched against the pass without: the same bits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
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
  std::vector<int> offset{0}, partner;  // every pair within 1.5 radius sums, i < j
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j)
      if (norm(x[i] - x[j]) < 1.5 * (radius[i] + radius[j])) partner.push_back(j);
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
    const forces::PairArrays la{offset.data(), partner.data(), nullptr, touching.data(), o.h.data(), prefetch};
    const forces::ParticleArrays pa{x.data(),    v.data(),        w.data(),   radius.data(),
                                    mass.data(), material.data(), o.f.data(), o.t.data()};
    std::vector<int> list(pairs), row(pairs);
    o.touching = forces::pair_overlaps(la, pa, 0, n, list.data(), row.data());
    auto batch = std::make_unique<ContactBatch>();
    std::vector<forces::Queued> queue;
    forces::Worst worst;
    forces::pair_contacts(la, pa, laws, list.data(), row.data(), o.touching, n, *batch, queue, worst);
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
