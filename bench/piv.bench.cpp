// SPDX-License-Identifier: GPL-3.0-or-later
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

// Speckle of Gaussian blobs (radius 2.5 px) summed on the pixel grid, each blob moved by the
// displacement field at its centre: (du, dv) plus, when `wavy`, sin waves of 1.5 px (u, along y,
// wavelength 800 px) and 1.0 px (v, along x, 1200 px): gradients up to 0.012 and 0.005.
Image speckle(int w, int h, double du, double dv, bool wavy = false) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-8, w + 8), uy(-8, h + 8), ua(0.5, 1.0);
  const double r = 2.5;
  const int n = static_cast<int>(0.5 * w * h / (M_PI * r * r));
  std::vector<double> acc(static_cast<std::size_t>(w) * h, 0.0);
  for (int k = 0; k < n; ++k) {
    double bx = ux(rng), by = uy(rng);
    const double a = ua(rng);
    if (wavy) {
      const double x0 = bx, y0 = by;
      bx += 1.5 * std::sin(2 * M_PI * y0 / 800), by += 1.0 * std::sin(2 * M_PI * x0 / 1200);
    }
    bx += du, by += dv;
    for (int y = std::max(0, int(by - 4 * r)); y <= std::min(h - 1, int(by + 4 * r)); ++y)
      for (int x = std::max(0, int(bx - 4 * r)); x <= std::min(w - 1, int(bx + 4 * r)); ++x)
        acc[static_cast<std::size_t>(y) * w + x] +=
            a * std::exp(-((x - bx) * (x - bx) + (y - by) * (y - by)) / (r * r));
  }
  Image im;
  im.width = w, im.height = h;
  im.pixels.resize(acc.size());
  for (std::size_t i = 0; i < acc.size(); ++i)
    im.pixels[i] = static_cast<float>(std::round(40 + 180 * std::min(1.0, acc[i])));
  return im;
}

void run_frame(benchmark::State& state, const Image& ref, const Image& def) {
  PivSettings s;
  s.subset = 32;
  s.step = 16;
  s.interpolation = static_cast<int>(state.range(0));
  const PivField grid = make_grid(ref.width, ref.height, s);
  std::size_t subsets = 0;
  double valid = 0, outside = 0, iterations = 0;
  for (auto _ : state) {
    PivField f = correlate(ref, def, grid, s);
    benchmark::DoNotOptimize(f);
    subsets += f.subsets.size();
    valid = f.valid_count();
    iterations = outside = 0;
    for (const auto& q : f.subsets) iterations += q.iterations, outside += q.flag == Flag::OutsideImage;
    iterations /= f.subsets.size();
  }
  state.counters["subsets"] = static_cast<double>(grid.subsets.size());
  state.counters["valid"] = valid;
  state.counters["outside"] = outside;        // flagged: the warped subset leaves the image
  state.counters["iterations"] = iterations;  // IC-GN iterations per subset, mean
  state.counters["subsets_per_second"] = benchmark::Counter(static_cast<double>(subsets), benchmark::Counter::kIsRate);
}

// A rigid sub-pixel shift (2.3, -1.7) px.
void BM_PivCameraFrame(benchmark::State& state) {
  static const Image ref = speckle(2688, 1520, 0, 0), def = speckle(2688, 1520, 2.3, -1.7);
  run_frame(state, ref, def);
}
BENCHMARK(BM_PivCameraFrame)->Arg(5)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// The same shift plus the sin waves: a non-uniform field, so that subsets start further from
// their solution and the shape function's gradients are busy.
void BM_PivCameraFrameWavy(benchmark::State& state) {
  static const Image ref = speckle(2688, 1520, 0, 0), def = speckle(2688, 1520, 2.3, -1.7, true);
  run_frame(state, ref, def);
}
BENCHMARK(BM_PivCameraFrameWavy)->Arg(5)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace
