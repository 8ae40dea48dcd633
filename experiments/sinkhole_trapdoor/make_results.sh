#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Runs the six sinkhole cases one after another (2 cores) and copies what is committed (pictures,
# tables, terminal output) into results/sinkhole_trapdoor/<case>/. Usage, from the repository root:
#   bash experiments/sinkhole_trapdoor/make_results.sh [case ...]     (default: all six)
# The binary is $DEMCAL (default ./build/release/demcal); THREADS=N runs each case on N threads (default:
# the case's, else all cores; the bits depend on it). Outputs in out/sinkhole/<case>/.
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(loose_dt1 dense_dt1 loose_dt2 dense_dt2 loose_dt3 dense_dt3)
for c in "${cases[@]}"; do
  cfg=experiments/sinkhole_trapdoor/$c.toml
  out=out/sinkhole/$c
  res=results/sinkhole_trapdoor/$c
  mkdir -p "$out" "$res"
  echo "== $c: $DEMCAL run $cfg --resume  ($(date -u +%FT%TZ))"
  # --resume: a fit log or packing left by an interrupted run is replayed / re-used
  "$DEMCAL" run "$cfg" --resume ${THREADS:+-t "$THREADS"} 2>&1 | tee "$out/terminal.txt"
  rm -f "$res"/*.png "$res"/*.pdf  # pictures an earlier version drew and this one does not
  cp "$out"/*.png "$out"/*.pdf "$out/summary.toml" "$out/series.csv" "$out/terminal.txt" "$res/"
  # the command as a user types it, with the version that ran it (not the path of the binary)
  echo "demcal run $cfg --resume${THREADS:+ -t $THREADS}   # $("$DEMCAL" --version | cut -d' ' -f1), via ${THREADS:+THREADS=$THREADS }bash experiments/sinkhole_trapdoor/make_results.sh $c, $(date -u +%F), $(nproc) cores" > "$res/COMMAND"
done
