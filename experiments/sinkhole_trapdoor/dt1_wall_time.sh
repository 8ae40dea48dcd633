#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The D_t/B = 1 cases from nothing (packing fit included) on this machine's cores, timed: writes
# results/sinkhole_trapdoor/dt1_wall_time.md (fit path, packing, drainage, total wall time).
# Outputs in out/sinkhole_walltime/<case>/ (removed first, so nothing is re-used).
#   bash experiments/sinkhole_trapdoor/dt1_wall_time.sh
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
out=results/sinkhole_trapdoor/dt1_wall_time.md
mkdir -p out/sinkhole_walltime
{
  echo "# D_t/B = 1 from nothing: wall time, packing included"
  echo
  echo "Made by \`bash experiments/sinkhole_trapdoor/dt1_wall_time.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores, demcal $("$DEMCAL" --version)."
  echo "Each case runs \`demcal run experiments/sinkhole_trapdoor/<case>.toml -o out/sinkhole_walltime/<case>\` in an empty"
  echo "directory: the packing fit (every evaluation prepares the full box), then the drainage to the open channel + 50 ms"
  echo "or 0.8 s. Target (issue: sinkhole): under 5 minutes on 2 cores."
  echo
  for c in loose_dt1 dense_dt1; do
    d=out/sinkhole_walltime/$c
    rm -rf "$d"
    t0=$(date +%s.%N)
    "$DEMCAL" run "experiments/sinkhole_trapdoor/$c.toml" -o "$d" > "$d.txt" 2>&1
    t1=$(date +%s.%N)
    echo "## $c: $(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.1f min", (b - a) / 60}') in all"
    echo
    echo '```'
    grep -vE '^\s*\[' "$d.txt"
    echo '```'
    echo
  done
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
