// SPDX-License-Identifier: GPL-3.0-or-later
// The throughput of the packed double square root and division at each vector width this CPU runs
// (SSE2's 2 lanes, AVX2's 4, AVX-512's 8): eight independent operations per iteration, so that the
// unit's issue rate, not its latency, is what is timed; items = instructions. A pair contact's law
// takes five square roots and four divisions (contact/contact_batch.hpp: the distance, sqrt(R*
// delta), sqrt(a m*), the Coulomb and the rolling caps; 1/(R_sum m_sum), 1/r and the two caps'
// divisions), so these rates bound the law's time per contact from below in every clone
// (results/bench/div_sqrt.md).
#include <immintrin.h>

#include <benchmark/benchmark.h>

namespace {

constexpr long kIterations = 1000;

// One width: V its register type, op the instruction under test on a (the inputs) with three.
#define DEMCAL_DIV_SQRT(name, isa, V, set1, add, op)                            \
  __attribute__((target(isa))) double name() {                                  \
    V a[8], acc = set1(0.0);                                                    \
    const V three = set1(3.0);                                                  \
    (void)three;                                                                \
    for (int k = 0; k < 8; ++k) a[k] = set1(1.0 + k);                           \
    for (long i = 0; i < kIterations; ++i)                                      \
      for (int k = 0; k < 8; ++k) {                                             \
        acc = add(acc, op);                                                     \
        asm volatile("" : "+v"(a[k])); /* the inputs opaque: nothing hoisted */ \
      }                                                                         \
    double out[sizeof(V) / sizeof(double)];                                     \
    __builtin_memcpy(out, &acc, sizeof out);                                    \
    return out[0];                                                              \
  }

DEMCAL_DIV_SQRT(sqrt_2, "sse2", __m128d, _mm_set1_pd, _mm_add_pd, _mm_sqrt_pd(a[k]))
DEMCAL_DIV_SQRT(div_2, "sse2", __m128d, _mm_set1_pd, _mm_add_pd, _mm_div_pd(three, a[k]))
DEMCAL_DIV_SQRT(sqrt_4, "avx2", __m256d, _mm256_set1_pd, _mm256_add_pd, _mm256_sqrt_pd(a[k]))
DEMCAL_DIV_SQRT(div_4, "avx2", __m256d, _mm256_set1_pd, _mm256_add_pd, _mm256_div_pd(three, a[k]))
DEMCAL_DIV_SQRT(sqrt_8, "avx512f", __m512d, _mm512_set1_pd, _mm512_add_pd, _mm512_mask_sqrt_pd(a[k], 0xFF, a[k]))
DEMCAL_DIV_SQRT(div_8, "avx512f", __m512d, _mm512_set1_pd, _mm512_add_pd, _mm512_div_pd(three, a[k]))
#undef DEMCAL_DIV_SQRT

void bench(benchmark::State& state, double (*f)(), bool runs) {
  if (!runs) {
    state.SkipWithError("this CPU lacks the instruction set");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(f());
  state.SetItemsProcessed(state.iterations() * kIterations * 8);
}

}  // namespace

BENCHMARK_CAPTURE(bench, SqrtPd_2_lanes_SSE2, sqrt_2, true);
BENCHMARK_CAPTURE(bench, SqrtPd_4_lanes_AVX2, sqrt_4, __builtin_cpu_supports("avx2"));
BENCHMARK_CAPTURE(bench, SqrtPd_8_lanes_AVX512, sqrt_8, __builtin_cpu_supports("avx512f"));
BENCHMARK_CAPTURE(bench, DivPd_2_lanes_SSE2, div_2, true);
BENCHMARK_CAPTURE(bench, DivPd_4_lanes_AVX2, div_4, __builtin_cpu_supports("avx2"));
BENCHMARK_CAPTURE(bench, DivPd_8_lanes_AVX512, div_8, __builtin_cpu_supports("avx512f"));
