#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The speed of two demcal builds side by side, interleaved (A B A B ...) so that the VM's noise
# falls on both alike; prints the medians. Used for the portable (default) against the native
# (-DDEMCAL_NATIVE=ON) build:
#   bash bench/portable_vs_native.sh A/demcal A/demcal_microbench B/demcal B/demcal_microbench [repeats]
# Measures, on one thread: particle-steps per second on the standard scene (20,000 spheres, the
# quasi-2D slab, `demcal bench`), on a trapdoor drainage (the default job's box settled, gate
# opened: `demcal bench --from ... --open-holes`), and PIV subsets per second (BM_PivCameraFrame/5
# of demcal_microbench: a camera frame, quintic B-spline, IC-GN).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 4 ] || { echo "usage: $0 A_demcal A_microbench B_demcal B_microbench [repeats]" >&2; exit 2; }
a=$1 am=$2 b=$3 bm=$4 repeats=${5:-5}
work=${DEMCAL_BENCH_DIR:-/tmp/demcal_portable_bench}
mkdir -p "$work/cache"
export OMP_NUM_THREADS=1

# the drainage state: the default trapdoor job up to (not including) the gate opening
if [ ! -f "$work/drain/checkpoint.h5" ]; then
  sed '/name = "open gate"/,$d' experiments/default/trapdoor_small.toml | sed '$d' > "$work/drain.toml"
  "$a" run "$work/drain.toml" -o "$work/drain" --force -q > /dev/null
fi
"$a" bench --particles 20000 --steps 1 --threads 1 --cache "$work/cache" > /dev/null  # settle once

rate() { awk '/particle_steps_per_second|particle-steps per second|particle-steps\/s/ {for (i = 1; i <= NF; ++i) if ($i ~ /^[0-9.]+e\+[0-9]+$/) {print $i; exit}}'; }
subsets() { awk '/^BM_PivCameraFrame\/5/ {for (i = 1; i <= NF; ++i) if ($i ~ /^subsets_per_second=/) {v = $i; sub("subsets_per_second=", "", v); m = 1; if (v ~ /k\/s$/) m = 1e3; sub("[k]?/s$", "", v); print v * m; exit}}'; }

declare -A runs
for r in $(seq "$repeats"); do
  for side in a b; do
    bin=${!side} mb=${side}m
    mb=${!mb}
    runs[$side.scene]+="$("$bin" bench --particles 20000 --steps 1500 --threads 1 --cache "$work/cache" | rate) "
    runs[$side.drain]+="$("$bin" bench --from "$work/drain/checkpoint.h5" --open-holes --steps 4000 --threads 1 | rate) "
    runs[$side.piv]+="$("$mb" --benchmark_filter='BM_PivCameraFrame/5' 2>/dev/null | subsets) "
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
printf "%-34s %16s %16s %8s\n" "median of $repeats, 1 thread" "A" "B" "B / A"
for k in scene drain piv; do
  ma=$(echo "${runs[a.$k]}" | median) mbv=$(echo "${runs[b.$k]}" | median)
  case $k in
    scene) label="standard scene, particle-steps/s" ;;
    drain) label="trapdoor drainage, particle-steps/s" ;;
    piv) label="PIV, subsets/s" ;;
  esac
  printf "%-34s %16.4g %16.4g %8.3f\n" "$label" "$ma" "$mbv" "$(awk -v x="$ma" -v y="$mbv" 'BEGIN {print y / x}')"
  echo "  A: ${runs[a.$k]}"
  echo "  B: ${runs[b.$k]}"
done
