// SPDX-License-Identifier: GPL-3.0-or-later
// Google Benchmark micro-benchmark of one contact-law evaluation (the inner kernel of the pair
// loop), for comparing changes to the law's arithmetic. Whole-simulation throughput is measured by
// `demcal bench`.
#include <benchmark/benchmark.h>

#include "contact/contact_law.hpp"

using namespace demcal;

static void BM_HertzMindlinEpsd2(benchmark::State& state) {
  const Material m{"sand", 3e8, 0.3, 2650};
  const PairLaw law = make_pair_law(m, m, {.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.3});
  ContactHistory h{};
  const double r = 1.2e-3, mass = 1.918131e-5;
  double overlap = 1e-5;
  for (auto _ : state) {
    const PairScales sc = pair_scales(2 * r - overlap, r, r, mass, mass);
    const ContactGeometry g =
        pair_geometry({0, 0, 1}, overlap, sc.r_eff, sc.m_eff, r, r, {0.01, 0, -0.01}, {0, 0, 0}, {0, 3, 0}, {0, 0, 1});
    ContactResult c = hertz_mindlin_epsd2(g, law, 3e-6, h);
    benchmark::DoNotOptimize(c);
    overlap += 1e-12;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HertzMindlinEpsd2);

// The SIMD block kernel on 64 random contacts (a mix of sticking and sliding, rolling torque free
// and capped, as in tests/contact/batch.test.cpp); items = contacts. The inputs are restored from a
// copy before each evaluation so every iteration does the same work.
#include <random>

#include "contact/contact_batch.hpp"
#include "contact/registry.hpp"

template <class B = ContactBatch>
static B& random_batch() {
  static B b{};
  const Material sand{"sand", 3e8, 0.3, 2650};
  const PairLaw law = make_pair_law(sand, sand, {.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.3});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1), radius(0.9e-3, 1.5e-3), frac(0.0, 0.02);
  for (int c = 0; c < ContactBatch::kSize; ++c) {
    const double ri = radius(rng), rj = radius(rng);
    double dx = u(rng), dy = u(rng), dz = u(rng);
    const double s = (ri + rj) * (1 - frac(rng)) / std::sqrt(dx * dx + dy * dy + dz * dz);
    b.dx[c] = s * dx, b.dy[c] = s * dy, b.dz[c] = s * dz;
    b.ri[c] = ri, b.rj[c] = rj, b.mi[c] = 2650 * 4.18879 * ri * ri * ri, b.mj[c] = 2650 * 4.18879 * rj * rj * rj;
    b.vx[c] = 0.3 * u(rng), b.vy[c] = 0.3 * u(rng), b.vz[c] = 0.3 * u(rng);
    b.wix[c] = 200 * u(rng), b.wiy[c] = 200 * u(rng), b.wiz[c] = 200 * u(rng);
    b.wjx[c] = 200 * u(rng), b.wjy[c] = 200 * u(rng), b.wjz[c] = 200 * u(rng);
    b.set_law(c, law);
    const double sh = c % 2 ? 1e-5 : 1e-7;
    b.sx[c] = sh * u(rng), b.sy[c] = sh * u(rng), b.sz[c] = sh * u(rng);
    b.mx[c] = sh * u(rng), b.my[c] = sh * u(rng), b.mz[c] = sh * u(rng);
  }
  return b;
}

// Through the registry, as the force pass calls it: the clone for this CPU (core/dispatch.hpp).
static void BM_HertzMindlinEpsd2Batch64(benchmark::State& state) {
  const auto kernel = find_contact_model("hertz_mindlin_epsd2").batch;
  static const ContactBatch start = random_batch();
  static ContactBatch b;
  b = start;
  for (auto _ : state) {
    std::copy(start.sx, start.sx + ContactBatch::kSize, b.sx);  // the same springs each time
    kernel(b, ContactBatch::kSize, 3e-6);
    benchmark::DoNotOptimize(b.fx[0]);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * ContactBatch::kSize);
}
BENCHMARK(BM_HertzMindlinEpsd2Batch64);
