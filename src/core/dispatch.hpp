// SPDX-License-Identifier: GPL-3.0-or-later
// Function multi-versioning for the hot kernels of the portable build: DEMCAL_HOT_KERNEL before a
// function compiles it for x86-64-v4 (AVX-512), x86-64-v3 (AVX2, FMA) and the x86-64 baseline,
// and the dynamic loader picks the clone the CPU runs once, at start-up (GCC target_clones, an
// ifunc). What such a function inlines (the contact laws, the B-spline weights) is compiled into
// each clone. The build has no FMA contraction (-ffp-contract=off), so every clone rounds alike
// and a run gives the same bits on every machine. In a native build (DEMCAL_NATIVE=ON), or with
// a compiler or target without clones, it is empty: one version for the build machine. Under a
// sanitizer (the tsan preset) it is empty too: the loader runs an ifunc's resolver while it
// relocates the binary, before the sanitizer's runtime is up, and the instrumented resolver
// crashed the ThreadSanitizer build at start-up.
#pragma once

#if !defined(DEMCAL_NATIVE_BUILD) && defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    defined(__linux__) && !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
#define DEMCAL_HOT_KERNEL __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#define DEMCAL_HAVE_CLONES 1
#else
#define DEMCAL_HOT_KERNEL
#define DEMCAL_HAVE_CLONES 0
#endif

namespace demcal {
// Which clone of the hot kernels this CPU runs ("x86-64-v4", "x86-64-v3", "x86-64", or "native"),
// for `demcal --version` and the benchmarks.
const char* kernel_isa();
}  // namespace demcal
