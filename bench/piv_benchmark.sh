#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# PIV speed on the paper's camera size (2688 x 1520 px, subset 32 px, step 16 px; quintic and
# cubic B-spline), on 1 and 2 threads, into results/piv/benchmark.md.
#   bash bench/piv_benchmark.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/release/demcal_microbench ] || bash scripts/setup
out=results/piv/benchmark.md
mkdir -p results/piv
{
  echo "# PIV benchmark"
  echo
  echo "Made by \`bash bench/piv_benchmark.sh\` (Google Benchmarks in bench/piv.bench.cpp) on"
  echo "$(date -u +%Y-%m-%d), demcal $(./build/release/demcal --version), $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))."
  echo "A 2688 x 1520 px synthetic speckle pair; subset 32 px, step 16 px; one seed with integer search,"
  echo "reliability-guided IC-GN (first-order shape) over every subset; both images' B-spline interpolants are"
  echo 'built inside the timed loop. Arg = B-spline degree. `BM_PivCameraFrame`: a rigid shift of (2.3, -1.7) px;'
  echo '`BM_PivCameraFrameWavy`: the same plus sin waves of 1.5 px (u) and 1.0 px (v) (bench/piv.bench.cpp).'
  echo 'Counters: subsets, valid subsets, outside (flagged because the warped subset leaves the image: edge rows and'
  echo 'columns), mean IC-GN iterations per subset, subsets per second.'
  echo 'Target (issue: PIV): 20,000 fully refined subsets per second on 2 cores.'
  echo
  for t in 1 2; do
    echo "## OMP_NUM_THREADS=$t"
    echo
    echo '```'
    OMP_NUM_THREADS=$t ./build/release/demcal_microbench --benchmark_filter=PivCameraFrame 2>/dev/null | grep -E 'BM_|Benchmark|---'
    echo '```'
    echo
  done
} > "$out"
echo "wrote $out"
