// Google Benchmark of the PIV at the paper's camera size: a 2688 x 1520 px speckle pair (rigid
// sub-pixel shift (2.3, -1.7) px), subset 32 px, spacing 16 px (about 15,700 subsets), one seed
// and reliability-guided propagation; counter "subsets_per_second". Threads: OMP_NUM_THREADS.
//   ./build/release/demcal_microbench --benchmark_filter=Piv
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "piv/correlate.hpp"

using namespace demcal::piv;

namespace {

// Speckle of Gaussian blobs (radius 2.5 px) summed on the pixel grid, shifted analytically.
Image speckle(int w, int h, double du, double dv) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-8, w + 8), uy(-8, h + 8), ua(0.5, 1.0);
  const double r = 2.5;
  const int n = static_cast<int>(0.5 * w * h / (M_PI * r * r));
  std::vector<double> acc(static_cast<std::size_t>(w) * h, 0.0);
  for (int k = 0; k < n; ++k) {
    const double bx = ux(rng) + du, by = uy(rng) + dv, a = ua(rng);
    for (int y = std::max(0, int(by - 4 * r)); y <= std::min(h - 1, int(by + 4 * r)); ++y)
      for (int x = std::max(0, int(bx - 4 * r)); x <= std::min(w - 1, int(bx + 4 * r)); ++x)
        acc[static_cast<std::size_t>(y) * w + x] += a * std::exp(-((x - bx) * (x - bx) + (y - by) * (y - by)) / (r * r));
  }
  Image im;
  im.width = w, im.height = h;
  im.pixels.resize(acc.size());
  for (std::size_t i = 0; i < acc.size(); ++i) im.pixels[i] = static_cast<float>(std::round(40 + 180 * std::min(1.0, acc[i])));
  return im;
}

void BM_PivCameraFrame(benchmark::State& state) {
  static const Image ref = speckle(2688, 1520, 0, 0), def = speckle(2688, 1520, 2.3, -1.7);
  PivSettings s;
  s.subset = 32;
  s.step = 16;
  s.interpolation = static_cast<int>(state.range(0));
  const PivField grid = make_grid(ref.width, ref.height, s);
  std::size_t subsets = 0;
  for (auto _ : state) {
    PivField f = correlate(ref, def, grid, s);
    benchmark::DoNotOptimize(f);
    subsets += f.subsets.size();
  }
  state.counters["subsets"] = static_cast<double>(grid.subsets.size());
  state.counters["subsets_per_second"] = benchmark::Counter(static_cast<double>(subsets), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PivCameraFrame)->Arg(5)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace
