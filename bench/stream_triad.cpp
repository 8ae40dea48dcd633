// SPDX-License-Identifier: GPL-3.0-or-later
// A STREAM-like triad (a[i] = b[i] + s c[i], McCalpin's STREAM kernel 4) for the memory limit of
// issue 29 item 3: the bandwidth this machine gives one and two threads, at array sizes that live
// in L2, in L3 and in main memory, so that demcal's bytes per particle-step can be set against the
// level its working set lives in. Bytes are counted as STREAM counts them: 24 per element (two
// reads, one write; the write-allocate read a cache makes is not counted). Each size runs
// `repeats` times after one untimed pass (pages touched, caches warm) and the best is reported,
// as STREAM does. Arrays are first touched by the threads that use them (each thread one block, no barrier
// between the passes of a timing).
//
//   demcal_stream [--repeats N] [--threads T ...]    (default: 20 repeats, threads 1 and 2)
// Prints a Markdown table: threads, array size (KiB per array), best GB/s (1e9 bytes per second).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

struct Aligned {
  explicit Aligned(std::size_t n)
      : p(static_cast<double*>(std::aligned_alloc(64, ((n * sizeof(double) + 63) / 64) * 64))) {
    if (!p) {
      std::fprintf(stderr, "demcal_stream: cannot allocate %zu doubles\n", n);
      std::exit(1);
    }
  }
  ~Aligned() { std::free(p); }
  Aligned(const Aligned&) = delete;
  Aligned& operator=(const Aligned&) = delete;
  double* p;
};

// Best bandwidth (bytes per second) of the triad over n elements on `threads` threads.
double triad(std::size_t n, int threads, int repeats) {
  Aligned a(n), b(n), c(n);
  const long long len = static_cast<long long>(n);
#pragma omp parallel num_threads(threads)
  {
    const long long t = omp_get_thread_num(), nt = omp_get_num_threads();
    for (long long i = len * t / nt; i < len * (t + 1) / nt; ++i) a.p[i] = 0.0, b.p[i] = 1.0, c.p[i] = 2.0;
  }
  const double s = 3.0;
  // many passes per timing where the arrays are small, so that one timing lasts ~1 ms or more
  const int passes = static_cast<int>(std::max<std::size_t>(1, (std::size_t{4} << 20) / n));
  double best = 0.0;
  for (int r = 0; r <= repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads)
    {
      // each thread its own static block, every pass, with no barrier between passes
      const long long t = omp_get_thread_num(), nt = omp_get_num_threads();
      const long long lo = len * t / nt, hi = len * (t + 1) / nt;
      for (int p = 0; p < passes; ++p)
        for (long long i = lo; i < hi; ++i) a.p[i] = b.p[i] + s * c.p[i];
    }
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r > 0) best = std::max(best, 24.0 * static_cast<double>(n) * passes / t);
  }
  // keep the result observable (a check as STREAM makes: every a[i] = 1 + 3 * 2)
  for (std::size_t i = 0; i < n; i += n / 7 + 1)
    if (a.p[i] != 7.0) {
      std::fprintf(stderr, "demcal_stream: wrong result a[%zu] = %g\n", i, a.p[i]);
      std::exit(1);
    }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 20;
  std::vector<int> threads;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--repeats" && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else if (arg == "--threads") {
      while (i + 1 < argc && argv[i + 1][0] != '-') threads.push_back(std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: demcal_stream [--repeats N] [--threads T ...]\n");
      return 2;
    }
  }
  if (repeats < 1 || std::any_of(threads.begin(), threads.end(), [](int t) { return t < 1; })) {
    std::fprintf(stderr, "demcal_stream: --repeats and --threads take positive integers\n");
    return 2;
  }
  if (threads.empty()) threads = {1, 2};
  // 128 KiB (L2), 4 MiB (L3), 256 MiB (main memory) per array
  const std::size_t sizes[] = {std::size_t{16} << 10, std::size_t{512} << 10, std::size_t{32} << 20};
  std::printf("| threads | KiB per array | triad GB/s (best of %d) |\n|---|---|---|\n", repeats);
  for (const int t : threads)
    for (const std::size_t n : sizes)
      std::printf("| %d | %zu | %.1f |\n", t, n * sizeof(double) / 1024, 1e-9 * triad(n, t, repeats));
  return 0;
}
