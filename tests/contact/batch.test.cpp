// SPDX-License-Identifier: GPL-3.0-or-later
// The SIMD block kernel (contact/contact_batch.hpp) against the per-contact path of the same law
// (pair_scales -> pair_geometry -> evaluate_contact): random contacts of two materials, new and
// old, sticking and sliding, rolling torque free and capped; every output agrees to 1e-12 of its
// scale (only the order of rounding may differ). First for the paper's law, then for every row of
// the contact registry: the law is written once, and this guards that both paths run it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "contact/contact_batch.hpp"
#include "contact/contact_law.hpp"
#include "contact/registry.hpp"
#include "core/dispatch.hpp"

using namespace demcal;

namespace {

struct Counts {
  int sliding = 0, capped = 0, checked = 0;
};

using PerContact = ContactResult (*)(const ContactGeometry&, const PairLaw&, double, ContactHistory&);
using Block = void (*)(ContactBatch&, int, double);

Counts compare_paths(const PairLaw (&laws)[3], PerContact per_contact, Block block) {
  const double dt = 2.9e-6;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1), radius(0.9e-3, 1.5e-3), frac(0.0, 0.05);
  auto vec = [&](double s) { return Vec3{s * u(rng), s * u(rng), s * u(rng)}; };
  int sliding = 0, capped = 0, checked = 0;
  for (int round = 0; round < 80; ++round) {
    ContactBatch b;
    const int n = 1 + round % ContactBatch::kSize;
    struct Want {
      ContactResult c;
      ContactHistory h;
      double ratio, scale_f, scale_t, scale_s, scale_m;
    };
    std::vector<Want> want(n);
    for (int c = 0; c < n; ++c) {
      const double ri = radius(rng), rj = radius(rng);
      const double mi = 2650 * 4.18879 * ri * ri * ri, mj = 2650 * 4.18879 * rj * rj * rj;
      const double overlap = frac(rng) * std::min(ri, rj);
      Vec3 dir = vec(1.0);
      dir = (1.0 / norm(dir)) * dir;
      const Vec3 d = (ri + rj - overlap) * dir;
      const Vec3 vi = vec(0.5), vj = vec(0.5), wi = vec(300), wj = vec(300);
      // a new contact, or one with a spring and stored torque (large ones: sliding, capped)
      ContactHistory h{};
      if (c % 3 != 0) h = {vec(c % 3 == 1 ? 1e-7 : 1e-5), vec(c % 3 == 1 ? 1e-9 : 1e-5)};
      const PairLaw& law = laws[(c / 3 + round) % 3];
      b.dx[c] = d.x, b.dy[c] = d.y, b.dz[c] = d.z;
      b.ri[c] = ri, b.rj[c] = rj, b.mi[c] = mi, b.mj[c] = mj;
      const Vec3 vr = vi - vj;
      b.vx[c] = vr.x, b.vy[c] = vr.y, b.vz[c] = vr.z;
      b.wix[c] = wi.x, b.wiy[c] = wi.y, b.wiz[c] = wi.z, b.wjx[c] = wj.x, b.wjy[c] = wj.y, b.wjz[c] = wj.z;
      b.set_law(c, law);
      b.sx[c] = h.spring.x, b.sy[c] = h.spring.y, b.sz[c] = h.spring.z;
      b.mx[c] = h.rolling_torque.x, b.my[c] = h.rolling_torque.y, b.mz[c] = h.rolling_torque.z;
      // the reference, as the pair loop used to call it
      const double r = norm(d);
      const PairScales sc = pair_scales(r, ri, rj, mi, mj);
      const Vec3 nn = sc.inv_r * d;
      const double ov = ri + rj - r;
      const ContactGeometry g = pair_geometry(nn, ov, sc.r_eff, sc.m_eff, ri, rj, vi, vj, wi, wj);
      Want& w = want[c];
      w.h = h;
      const Vec3 spring_in = h.spring;
      w.c = per_contact(g, law, dt, w.h);
      w.ratio = ov / std::min(ri, rj);
      w.scale_f = std::fabs(w.c.normal_force) + norm(w.c.tangential);
      w.scale_t = std::max(ri, rj) * w.scale_f + norm(w.c.rolling);
      w.scale_s = norm(spring_in) + dt * norm(g.v_tr) + 1e-30;
      w.scale_m = norm(h.rolling_torque) + norm(w.c.rolling) + 1e-30;
      const Vec3 xi = spring_in + dt * g.v_tr;
      sliding += norm(w.h.spring) < 0.999 * norm(xi - dot(xi, nn) * nn);
      capped += law.rolling_friction > 0 &&
                std::fabs(norm(w.c.rolling) - law.rolling_friction * g.r_eff * std::fabs(w.c.normal_force)) <
                    1e-9 * norm(w.c.rolling);
    }
    block(b, n, dt);
    for (int c = 0; c < n; ++c) {
      const Want& w = want[c];
      const double tol = 1e-12;
      const Vec3 r = w.c.rolling;
      EXPECT_NEAR(b.fx[c], w.c.force_i.x, tol * w.scale_f);
      EXPECT_NEAR(b.fy[c], w.c.force_i.y, tol * w.scale_f);
      EXPECT_NEAR(b.fz[c], w.c.force_i.z, tol * w.scale_f);
      EXPECT_NEAR(b.fn[c], w.c.normal_force, tol * w.scale_f);
      EXPECT_NEAR(b.sx[c], w.h.spring.x, tol * w.scale_s);
      EXPECT_NEAR(b.sy[c], w.h.spring.y, tol * w.scale_s);
      EXPECT_NEAR(b.sz[c], w.h.spring.z, tol * w.scale_s);
      // the stored rolling torque (for EPSD2 the torque applied, r; CDT stores none)
      EXPECT_NEAR(b.mx[c], w.h.rolling_torque.x, tol * w.scale_m);
      EXPECT_NEAR(b.my[c], w.h.rolling_torque.y, tol * w.scale_m);
      EXPECT_NEAR(b.mz[c], w.h.rolling_torque.z, tol * w.scale_m);
      EXPECT_NEAR(b.overlap_ratio(c), w.ratio, 1e-14);
      // torques: -(c_i n x F_t + M) on i, M - c_j n x F_t on j
      const double r_ = std::sqrt(b.dx[c] * b.dx[c] + b.dy[c] * b.dy[c] + b.dz[c] * b.dz[c]);
      const Vec3 nn{b.dx[c] / r_, b.dy[c] / r_, b.dz[c] / r_};
      const double ov = b.ri[c] + b.rj[c] - r_;
      const Vec3 q = cross(nn, w.c.tangential);
      const Vec3 ti = -1.0 * (lever_arm(b.ri[c], ov) * q + r), tj = r - lever_arm(b.rj[c], ov) * q;
      EXPECT_NEAR(b.tix[c], ti.x, tol * w.scale_t);
      EXPECT_NEAR(b.tiy[c], ti.y, tol * w.scale_t);
      EXPECT_NEAR(b.tiz[c], ti.z, tol * w.scale_t);
      EXPECT_NEAR(b.tjx[c], tj.x, tol * w.scale_t);
      EXPECT_NEAR(b.tjy[c], tj.y, tol * w.scale_t);
      EXPECT_NEAR(b.tjz[c], tj.z, tol * w.scale_t);
      ++checked;
    }
  }
  return {sliding, capped, checked};
}

// Three pair laws of a registry row: sand-sand, sand-glass, glass-glass (rolling resistance and
// springs as the row's law takes them).
struct RowLaws {
  PairLaw law[3];
};
RowLaws row_laws(const ContactModel& m) {
  const Material sand{"sand", 3e8, 0.3, 2650}, glass{"glass", 6e10, 0.22, 2500};
  const bool springs = m.name == "hooke_history";
  auto in = [&](double e, double mu, double mu_r, double kn) {
    Interaction i{.restitution = e, .friction = mu, .rolling_friction = springs ? 0.0 : mu_r};
    if (springs) i.normal_stiffness = kn;
    return i;
  };
  return {{make_pair_law(sand, sand, in(0.2, 0.4, 0.3, 2e4)), make_pair_law(sand, glass, in(0.5, 0.25, 0.1, 5e4)),
           make_pair_law(glass, glass, in(0.9, 0.0, 0.0, 1e5))}};
}

}  // namespace

TEST(ContactBatch, AgreesWithThePerContactLawOnRandomContacts) {
  const Material sand{"sand", 3e8, 0.3, 2650}, glass{"glass", 6e10, 0.22, 2500};
  const PairLaw laws[] = {make_pair_law(sand, sand, {0.2, 0.4, 0.3, true}),
                          make_pair_law(sand, glass, {0.5, 0.25, 0.1, true}),
                          make_pair_law(glass, glass, {0.9, 0.0, 0.0, true})};
  const Counts k = compare_paths(laws, hertz_mindlin_epsd2, hertz_mindlin_epsd2_batch);
  const int sliding = k.sliding, capped = k.capped, checked = k.checked;
  std::printf("checked %d contacts: %d sliding, %d with the rolling torque capped\n", checked, sliding, capped);
  EXPECT_GT(sliding, 50);  // both branches of both laws were exercised
  EXPECT_GT(capped, 50);
  EXPECT_GT(checked - sliding, 50);
}

TEST(ContactBatch, EveryRegisteredLawRunsTheSameArithmeticInBothPaths) {
  for (const ContactModel& m : contact_models()) {
    const RowLaws laws = row_laws(m);
    const Counts k = compare_paths(laws.law, m.contact, m.batch);
    std::printf("%s: checked %d contacts, %d sliding\n", m.name.c_str(), k.checked, k.sliding);
    EXPECT_GT(k.sliding, 50) << m.name;
    EXPECT_GT(k.checked - k.sliding, 50) << m.name;
  }
}

// The walls' block path (LawBatch: the geometry formed by wall_geometry, the law in SIMD lanes)
// gives the per-contact path's bits, for every registered law and on every kernel clone this CPU
// runs: random sphere-wall contacts of three materials, new and old, sticking and sliding, rolling
// torque free and capped, and moving walls. Equal, not near: the block runs the same operations.
TEST(LawBatch, GivesTheWallContactsThePerContactPathsBitsForEveryLawAndClone) {
  const Isa was = kernel_isa_level();
  int sliding = 0, checked = 0, clones = 0;
  for (const Isa isa : kAllIsas) {
    if (!cpu_runs(isa)) continue;
    use_kernel_isa(isa);
    ++clones;
    for (const ContactModel& m : contact_models()) {
      const RowLaws row = row_laws(m);
      const PairLaw* laws = row.law;
      std::mt19937_64 rng(23);
      std::uniform_real_distribution<double> u(-1, 1), radius(0.9e-3, 1.5e-3), frac(0.0, 0.05);
      auto vec = [&](double s) { return Vec3{s * u(rng), s * u(rng), s * u(rng)}; };
      const double dt = 2.9e-6;
      for (int round = 0; round < 40; ++round) {
        const int n = 1 + (7 * round) % LawBatch::kSize;
        LawBatch b;
        std::vector<ContactGeometry> geo(n);
        std::vector<ContactHistory> hist(n);
        std::vector<const PairLaw*> law(n);
        for (int c = 0; c < n; ++c) {
          const double r = radius(rng), mass = 2650 * 4.18879 * r * r * r;
          Vec3 nn = vec(1.0);
          nn = (1.0 / norm(nn)) * nn;
          const Vec3 vw = c % 4 == 0 ? vec(0.01) : Vec3{};  // a lifted cylinder, a still floor
          geo[c] = wall_geometry(nn, frac(rng) * r, r, mass, vec(0.5), vec(300), vw);
          if (c % 3 != 0) hist[c] = {vec(c % 3 == 1 ? 1e-7 : 1e-5), vec(c % 3 == 1 ? 1e-9 : 1e-5)};
          law[c] = &laws[(c / 3 + round) % 3];
          b.set(c, geo[c], *law[c], hist[c]);
        }
        m.law_batch(b, n, dt);
        for (int c = 0; c < n; ++c) {
          ContactHistory h = hist[c];
          const ContactResult want = m.contact(geo[c], *law[c], dt, h);
          const ContactResult got = b.result(c, geo[c].n);
          const ContactHistory got_h = b.history(c);
          for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(got.force_i[a], want.force_i[a]) << m.name << " lane " << c;
            EXPECT_EQ(got.tangential[a], want.tangential[a]) << m.name << " lane " << c;
            EXPECT_EQ(got.rolling[a], want.rolling[a]) << m.name << " lane " << c;
            EXPECT_EQ(got_h.spring[a], h.spring[a]) << m.name << " lane " << c;
            EXPECT_EQ(got_h.rolling_torque[a], h.rolling_torque[a]) << m.name << " lane " << c;
          }
          EXPECT_EQ(got.normal_force, want.normal_force) << m.name;
          const Vec3 xi = hist[c].spring + dt * geo[c].v_tr;
          sliding += norm(h.spring) < 0.999 * norm(xi - dot(xi, geo[c].n) * geo[c].n);
          ++checked;
        }
      }
    }
  }
  use_kernel_isa(was);
  std::printf("checked %d wall contacts on %d clone(s): %d sliding\n", checked, clones, sliding);
  EXPECT_GE(clones, 1);
  EXPECT_GT(sliding, 100);
  EXPECT_GT(checked - sliding, 100);
}
