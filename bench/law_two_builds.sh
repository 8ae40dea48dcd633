#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The pairs' law block of two builds side by side, per kernel clone: demcal_microbench's
# BM_HertzMindlinEpsd2Batch64 (64 contacts through the registry's kernel, in cache, the same
# springs each time) with every clone this CPU runs (DEMCAL_ISA), A and B interleaved round by round
# so that this VM's slow spells fall on both alike; nanoseconds per contact, medians of ROUNDS (7).
# The law alone: what a change to the law's block does, without the gather, the scatter and the
# walls around it (bench/two_builds.sh times whole scenes). Writes the Markdown table to stdout.
#   bash bench/law_two_builds.sh A/demcal_microbench B/demcal_microbench [label_A label_B]
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: $0 A_demcal_microbench B_demcal_microbench [label_A label_B]" >&2; exit 2; }
a=$1 b=$2 la=${3:-A} lb=${4:-B}
for x in "$a" "$b"; do [ -x "$x" ] || { echo "$0: $x is not an executable" >&2; exit 2; }; done
ROUNDS=${ROUNDS:-7}
isas=()
for isa in x86-64 x86-64-v3 x86-64-v4; do
  DEMCAL_ISA=$isa "$a" --benchmark_list_tests > /dev/null 2>&1 && DEMCAL_ISA=$isa "$b" --benchmark_list_tests > /dev/null 2>&1 &&
    isas+=("$isa")
done
# ns per contact of one run (64 contacts per iteration)
ns() {
  DEMCAL_ISA=$2 "$1" --benchmark_filter='^BM_HertzMindlinEpsd2Batch64$' --benchmark_min_time=0.3 --benchmark_format=csv \
    2> /dev/null | awk -F, '/BM_HertzMindlinEpsd2Batch64/ {printf "%.2f\n", $4 / 64}'
}
declare -A R
for r in $(seq "$ROUNDS"); do
  for isa in "${isas[@]}"; do
    for side in a b; do R[$side.$isa]+="$(ns "${!side}" "$isa") "; done
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : 0.5 * (v[NR / 2] + v[NR / 2 + 1])}'; }
cpu=$(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2}')
echo "# The pairs' law block, two builds: $la and $lb"
echo
echo "Made by \`ROUNDS=$ROUNDS bash bench/law_two_builds.sh $a $b $la $lb\` on $(date -u +%Y-%m-%d), $cpu, $(nproc) cores."
echo "\`demcal_microbench --benchmark_filter=BM_HertzMindlinEpsd2Batch64\` (64 contacts through the registry's kernel, in cache),"
echo "each clone by DEMCAL_ISA; nanoseconds per contact, median of $ROUNDS interleaved rounds (the rounds' values in brackets),"
echo "and the ratio of the fastest rounds (this VM's slow spells only ever slow a run down)."
echo
echo "| clone | $la | $lb | $lb / $la (time, medians) | $lb / $la (time, fastest rounds) |"
echo "|---|---|---|---|---|"
for isa in "${isas[@]}"; do
  ma=$(echo "${R[a.$isa]}" | median) mb=$(echo "${R[b.$isa]}" | median)
  fa=$(echo "${R[a.$isa]}" | tr ' ' '\n' | grep -v '^$' | sort -g | head -1)
  fb=$(echo "${R[b.$isa]}" | tr ' ' '\n' | grep -v '^$' | sort -g | head -1)
  echo "| $isa | $ma (${R[a.$isa]% }) | $mb (${R[b.$isa]% }) | $(awk -v x="$ma" -v y="$mb" 'BEGIN {printf "%.3f", y / x}') | $(awk -v x="$fa" -v y="$fb" 'BEGIN {printf "%.3f", y / x}') |"
done
