#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# PIV subsets per second with every kernel clone this CPU runs (issue 29 item 2): BM_PivCameraFrame
# of demcal_microbench (a camera frame of the sinkhole box, 10 mm subsets, quintic (5) and cubic
# (3) B-spline interpolation, IC-GN), ROUNDS interleaved rounds (3), each running every clone one
# after the other (DEMCAL_ISA), one thread. Medians; writes results/bench/clones_piv.md. No
# LIGGGHTS row: LIGGGHTS has no PIV (the lab uses GeoPIV-RG in MATLAB, which is not here).
#
#   bash bench/piv_clones.sh          (about 2 minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
MICRO=${MICRO:-./build/release/demcal_microbench}
DEMCAL=${DEMCAL:-./build/release/demcal}
ROUNDS=${ROUNDS:-3}
[ -x "$MICRO" ] || bash scripts/setup
work=out/bench_clones
mkdir -p "$work"
export OMP_NUM_THREADS=1
isas=()
for isa in x86-64 x86-64-v3 x86-64-v4; do
  DEMCAL_ISA=$isa "$DEMCAL" --version > /dev/null 2>&1 && isas+=("$isa")
done
# subsets per second of one benchmark line (k/s or M/s suffixes as Google Benchmark prints them)
subsets() {
  awk -v name="$1" 'index($1, name) == 1 {for (i = 1; i <= NF; ++i) if ($i ~ /^subsets_per_second=/) {
    v = $i; sub("subsets_per_second=", "", v); m = 1; if (v ~ /k\/s$/) m = 1e3; if (v ~ /M\/s$/) m = 1e6
    sub("[kM]?/s$", "", v); print v * m; exit}}'
}
declare -A R
for r in $(seq 1 "$ROUNDS"); do
  for isa in "${isas[@]}"; do
    echo "round $r, $isa"
    t=$work/piv_${isa}_r$r.txt
    DEMCAL_ISA=$isa "$MICRO" --benchmark_filter='^BM_PivCameraFrame/' > "$t" 2> /dev/null
    for k in 5 3; do R["$isa|$k"]+="$(subsets "BM_PivCameraFrame/$k/" < "$t") "; done
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : 0.5 * (v[NR / 2] + v[NR / 2 + 1])}'; }
k() { awk -v x="$1" 'BEGIN {printf "%.1f", x / 1e3}'; }
out=results/bench/clones_piv.md
cpu=$(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2}')
{
  echo "# Kernel clones: PIV subsets per second"
  echo
  echo "Made by \`bash bench/piv_clones.sh\` (ROUNDS=$ROUNDS) on $(date -u +%Y-%m-%d), $cpu, one thread,"
  echo "demcal $("$DEMCAL" --version | sed 's/ (kernels.*//')."
  echo "\`DEMCAL_ISA=<clone> demcal_microbench --benchmark_filter='^BM_PivCameraFrame/'\`: thousand subsets per second,"
  echo "median of $ROUNDS interleaved rounds, in brackets the rounds' values. Every clone gives the same bits"
  echo "(\`IsaClones.*\`: every subset's displacement, shape, ZNCC and iteration count)."
  echo
  echo "| clone | quintic B-spline | cubic B-spline | quintic, to the baseline |"
  echo "|---|---|---|---|"
  base=$(echo "${R["x86-64|5"]}" | median)
  for isa in "${isas[@]}"; do
    q=$(echo "${R["$isa|5"]}" | median)
    c=$(echo "${R["$isa|3"]}" | median)
    lq=$(for v in ${R["$isa|5"]}; do k "$v"; echo -n " "; done)
    lc=$(for v in ${R["$isa|3"]}; do k "$v"; echo -n " "; done)
    echo "| $isa | $(k "$q") (${lq% }) | $(k "$c") (${lc% }) | $(awk -v a="$q" -v b="$base" 'BEGIN {printf "%.2fx", a / b}') |"
  done
} > "$out"
cat "$out"
