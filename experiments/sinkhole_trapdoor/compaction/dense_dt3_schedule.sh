#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Issue 27 item 5: the dense D_t/B = 3 packing as committed in results/sinkhole_trapdoor/dense_dt3
# (three 50 mm layers, each tapped 30 times at Gamma = 5 after it is placed, so the lower layers are
# tapped again with every layer above them; 82.7 min, e = 0.548 in the core) made cheaper: the same box,
# the same seed, tapped only once it is whole (tap_from_layer = 3), with 30 taps as before (A) and
# with 10 taps of a shorter rest (B). Each variant is `demcal run <variant> --packing-only` on 2
# threads (as the committed packing ran), one after the other; the table gives the void ratios, the
# simulated time and the wall time beside the committed dense_dt3 packing's.
# Usage from the repository root (B about 30 min on 2 cores, A about 3 times that):
#   bash experiments/sinkhole_trapdoor/compaction/dense_dt3_schedule.sh [A] [B] > results/sinkhole_trapdoor/dense_dt3_schedule.md
# (default: both)
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
OUT=out/sinkhole/dense_dt3_schedule
mkdir -p "$OUT"
variant() {  # name taps rest
  sed -e "/^tap_from_layer/d" -e "s/^tap_count = .*/tap_count = $2/" -e "s/^tap_rest = .*/tap_rest = $3\ntap_from_layer = 3/" \
      -e "s|^directory = .*|directory = \"$OUT/$1\"|" -e "s/^max_evaluations = .*/max_evaluations = 1/" \
      experiments/sinkhole_trapdoor/dense_dt3.toml > "$OUT/$1.toml"
}
variant A_last_layer_30_taps 30 0.03
variant B_last_layer_10_taps 10 0.01
chosen=()
for a in "${@:-A B}"; do
  for v in $a; do
    case $v in A) chosen+=(A_last_layer_30_taps) ;; B) chosen+=(B_last_layer_10_taps) ;; *) echo "unknown variant $v (A or B)" >&2; exit 2 ;; esac
  done
done
for v in "${chosen[@]}"; do
  "$DEMCAL" run "$OUT/$v.toml" -o "$OUT/$v" --packing-only -t 2 --resume > "$OUT/$v.log" 2>&1
done
echo "# The dense D_t/B = 3 packing, tapped once the box is whole"
echo
echo "Made by \`bash experiments/sinkhole_trapdoor/compaction/dense_dt3_schedule.sh $*\` ($("$DEMCAL" --version | head -1), $(date -u +%F), $(nproc) cores, 2 threads). The committed packing (results/sinkhole_trapdoor/dense_dt3, 0.1.0+039dbb8, 2 threads, builds beside it for about 25 of its minutes) taps each of the three layers 30 times after placing it."
echo
echo "| packing | taps | rest (s) | particles | e core | e whole layer | simulated (s) | wall (s) |"
echo "|---|---|---|---|---|---|---|---|"
sim0=$(grep -o 't = [0-9.]* s' results/sinkhole_trapdoor/dense_dt3/terminal.txt | awk '{print $3}' | sort -g | tail -1)
echo "| committed: every layer tapped | 3 x 30 | 0.03 | 28374 | 0.548 | 0.563 | ${sim0:-7.9} (its last progress line) | 4960 |"
for v in "${chosen[@]}"; do
  s=$OUT/$v/packing_summary.toml
  g() { awk -F' = ' -v k="$1" '$1 == k {print $2}' "$s"; }
  taps=$(grep '^tap_count' "$OUT/$v.toml" | awk '{print $3}'); rest=$(grep '^tap_rest' "$OUT/$v.toml" | awk '{print $3}')
  echo "| $v | $taps (last layer) | $rest | $(g particles) | $(g void_ratio_core) | $(g void_ratio_whole_layer) | $(g packing_simulated_s) | $(g packing_wall_s) |"
done
