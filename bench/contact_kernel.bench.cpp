// Google Benchmark micro-benchmark of one contact-law evaluation (the inner kernel of the pair
// loop), for comparing changes to the law's arithmetic. Whole-simulation throughput is measured by
// `demcal bench`.
#include <benchmark/benchmark.h>

#include "contact/contact_law.hpp"

using namespace demcal;

static void BM_HertzMindlinEpsd2(benchmark::State& state) {
  const Material m{"sand", 3e8, 0.3, 2650};
  const PairLaw law = make_pair_law(m, m, {0.2, 0.4, 0.3, true});
  ContactHistory h{};
  const double r = 1.2e-3, mass = 1.918131e-5;
  double overlap = 1e-5;
  for (auto _ : state) {
    const PairScales sc = pair_scales(2 * r - overlap, r, r, mass, mass);
    const ContactGeometry g = pair_geometry({0, 0, 1}, overlap, sc.r_eff, sc.m_eff, r, r, {0.01, 0, -0.01}, {0, 0, 0},
                                            {0, 3, 0}, {0, 0, 1});
    ContactResult c = hertz_mindlin_epsd2(g, law, 3e-6, h);
    benchmark::DoNotOptimize(c);
    overlap += 1e-12;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HertzMindlinEpsd2);
