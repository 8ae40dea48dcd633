#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Drainage throughput of the six sinkhole cases, timed on their own packings: each case's
# packing.h5 (made by make_results.sh) is loaded, its gate opened, and 20,000 steps (58.6 ms of
# drainage) are timed with `demcal bench --from ... --open-holes` on 1 and 2 threads.
# Writes results/sinkhole_trapdoor/drain_speed.md. Usage, from the repository root:
#   bash experiments/sinkhole_trapdoor/drain_speed.sh
# The binary is $DEMCAL (default ./build/release/demcal); $BASELINE, if set, is a second binary
# timed the same way beside it (e.g. a build of an earlier commit).
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
STEPS=${STEPS:-20000}
out=results/sinkhole_trapdoor/drain_speed.md
cases=(loose_dt1 dense_dt1 loose_dt2 dense_dt2 loose_dt3 dense_dt3)
rate() { "$1" bench --from "$2" --open-holes --steps "$STEPS" -t "$3" | sed -nE 's/^particle_steps_per_second: (.*)/\1/p'; }
{
  echo "# Drainage throughput of the six cases"
  echo
  echo "Made by \`bash experiments/sinkhole_trapdoor/drain_speed.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores,"
  echo "demcal $("$DEMCAL" --version)${BASELINE:+, baseline $("$BASELINE" --version) (\`$BASELINE\`)}."
  echo "Each case's packing (out/sinkhole/<case>/packing.h5) with its gate opened, $STEPS steps timed"
  echo "(\`demcal bench --from out/sinkhole/<case>/packing.h5 --open-holes --steps $STEPS -t N\`);"
  echo "particle-steps per second over the stepping time (sinks remove grains as they go)."
  echo
  if [ -n "${BASELINE:-}" ]; then
    echo "| case | particles | 1 thread | 2 threads | baseline 1 thread | baseline 2 threads |"
    echo "|---|---|---|---|---|---|"
  else
    echo "| case | particles | 1 thread | 2 threads |"
    echo "|---|---|---|---|"
  fi
  for c in "${cases[@]}"; do
    p=out/sinkhole/$c/packing.h5
    [ -f "$p" ] || { echo "| $c | (no packing: run make_results.sh $c) | | |"; continue; }
    n=$("$DEMCAL" bench --from "$p" --steps 1 -t 1 | sed -nE 's/^state: .* \(([0-9]+) particles.*/\1/p')
    row="| $c | $n"
    for t in 1 2; do row="$row | $(printf %.1f "$(awk -v r="$(rate "$DEMCAL" "$p" $t)" 'BEGIN {print r / 1e6}')") M"; done
    if [ -n "${BASELINE:-}" ]; then
      for t in 1 2; do row="$row | $(printf %.1f "$(awk -v r="$(rate "$BASELINE" "$p" $t)" 'BEGIN {print r / 1e6}')") M"; done
    fi
    echo "$row |"
  done
  echo
  if [ -f results/bench/liggghts_side_by_side.md ]; then
    echo "For scale, LIGGGHTS 3.8 on this machine (results/bench/liggghts_side_by_side.md, the anchor trapdoor box with"
    echo "flat faces, about 7,100 grains, fill to drainage):"
    echo
    grep '^| LIGGGHTS' results/bench/liggghts_side_by_side.md | sed 's/^/    /'
  fi
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
