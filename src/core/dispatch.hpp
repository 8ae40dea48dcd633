// SPDX-License-Identifier: GPL-3.0-or-later
// Per-instruction-set versions of the hot kernels of the portable build, chosen at run time. A hot
// kernel is written once as an always-inlined body; DEMCAL_KERNEL_CLONES compiles it three times,
// for x86-64-v4 (AVX-512), x86-64-v3 (AVX2) and the x86-64 baseline (SSE2), each with GCC's
// `target` attribute, so that what the body inlines (the contact laws, the B-spline weights) is
// vectorised at that clone's width; a call goes to the clone kernel_isa_level() names. That is the
// best the CPU runs, or the one DEMCAL_ISA names (x86-64, x86-64-v3, x86-64-v4), refused with a
// clear error where the CPU lacks it: for benchmarks and for the test that runs every clone and
// asserts the same bits (tests/core/isa_clones.test.cpp). Every clone gives the same bits: the
// build has no FMA contraction (-ffp-contract=off, each a*b+c rounds twice as written) and no sum
// whose order depends on the lane width (piv/correlate.cpp sums in a fixed number of partial sums).
// In a native build (DEMCAL_NATIVE=ON), or with a compiler or target without `target`
// attributes, there is one version, for the build machine (and DEMCAL_ISA is refused). Under a
// sanitizer there is one version too (the instrumented clones are not what is being tested).
#pragma once
#include <atomic>
#include <string>

#if !defined(DEMCAL_NATIVE_BUILD) && defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    defined(__linux__) && !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
#define DEMCAL_HAVE_CLONES 1
#else
#define DEMCAL_HAVE_CLONES 0
#endif

namespace demcal {

// The clones, by level: 0 the x86-64 baseline, 1 x86-64-v3, 2 x86-64-v4.
enum class Isa : int { X86_64 = 0, X86_64_V3 = 1, X86_64_V4 = 2 };
inline constexpr Isa kAllIsas[] = {Isa::X86_64, Isa::X86_64_V3, Isa::X86_64_V4};

const char* isa_name(Isa i);  // "x86-64", "x86-64-v3", "x86-64-v4"
// Whether this build has clones and the CPU runs this one.
bool cpu_runs(Isa i);
// The clone the kernels run now: DEMCAL_ISA if set (InputError where the value is unknown, the CPU
// lacks it or the build has no clones), else the best the CPU runs. Read once; main() and the
// Python module call it at start so that a bad DEMCAL_ISA is reported before any work.
Isa kernel_isa_level();
// For tests and benchmarks: run the kernels as clone i from now on (InputError where !cpu_runs(i)).
void use_kernel_isa(Isa i);
// What `demcal --version` and the benchmarks print: "x86-64-v4 (AVX-512)", "native (-march=native)", ...
std::string kernel_isa();

namespace detail {
// -1 until resolved; atomic: every kernel call reads it, from any thread, and the first may set it
std::atomic<int>& isa_slot();
}  // namespace detail
inline int current_isa_index() {
  const int v = detail::isa_slot().load(std::memory_order_relaxed);
  return v >= 0 ? v : static_cast<int>(kernel_isa_level());
}

}  // namespace demcal

// Defines `ret name(params)` that calls the clone of `body` (an always-inlined function or
// function template taking `args`) for the current instruction set. `body` is written once.
// DEMCAL_KERNEL_CLONES_EACH names a body per clone (x86-64-v4, x86-64-v3, the baseline): for a
// kernel whose best data layout depends on the register width (piv/bspline.hpp's quintic taps),
// e.g. one template instantiated with another layout; each body must give the same bits.
#if DEMCAL_HAVE_CLONES
#define DEMCAL_KERNEL_CLONES_EACH(ret, name, body_v4, body_v3, body_base, params, args)          \
  __attribute__((target("arch=x86-64-v4"))) static ret name##_v4 params { return body_v4 args; } \
  __attribute__((target("arch=x86-64-v3"))) static ret name##_v3 params { return body_v3 args; } \
  static ret name##_base params { return body_base args; }                                       \
  ret name params {                                                                              \
    switch (::demcal::current_isa_index()) {                                                     \
      case 2:                                                                                    \
        return name##_v4 args;                                                                   \
      case 1:                                                                                    \
        return name##_v3 args;                                                                   \
      default:                                                                                   \
        return name##_base args;                                                                 \
    }                                                                                            \
  }
#elif defined(__AVX512F__)
#define DEMCAL_KERNEL_CLONES_EACH(ret, name, body_v4, body_v3, body_base, params, args) \
  ret name params { return body_v4 args; }
#elif defined(__AVX2__)
#define DEMCAL_KERNEL_CLONES_EACH(ret, name, body_v4, body_v3, body_base, params, args) \
  ret name params { return body_v3 args; }
#else
#define DEMCAL_KERNEL_CLONES_EACH(ret, name, body_v4, body_v3, body_base, params, args) \
  ret name params { return body_base args; }
#endif
#define DEMCAL_KERNEL_CLONES(ret, name, body, params, args) \
  DEMCAL_KERNEL_CLONES_EACH(ret, name, body, body, body, params, args)
