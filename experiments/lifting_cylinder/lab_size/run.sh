#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The lab's own lifting-cylinder test (D = H = 100 mm, mu_r = 0.3, one seed on 2 threads) run once
# (issue 29 item 4): fill, settle, lift at 8 mm/s, rest. Writes results/bench/lab_size.md with its
# wall time, particle count, particle-steps per second and every estimator's angle. Resumable: an
# interrupted run is continued from its log (--resume). Run it on a quiet machine.
#   bash experiments/lifting_cylinder/lab_size/run.sh [DEMCAL_BINARY]      (1-2 h on 2 cores)
# CFG=<config> runs another config of this folder instead (lab_size_rf05.toml: the time step at 0.5
# of the Rayleigh time), into out/<its name> and results/bench/<its name>.md.
# NOTE="..." adds a sentence to the report (what ran beside it, say).
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
cd "$root"
D=${1:-${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}}
cfg=${CFG:-experiments/lifting_cylinder/lab_size/lab_size.toml}
name=$(basename "$cfg" .toml)
out=out/$name
report=results/bench/$name.md
rf=$(awk -F'[= #]+' '/^rayleigh_fraction/ {print $2}' "$cfg")
mkdir -p "$out"
resume=()
[ -f "$out/sweep.log.h5" ] && resume=(--resume)
"$D" sweep "$cfg" -o "$out" "${resume[@]}" 2>&1 | tee -a "$out/terminal.txt"  # a resumed invocation appends
# a measurement of the (one) evaluation, from sweep.csv's per-seed column (<name>_seed1)
m() { awk -F, -v col="$1_seed1" 'NR == 1 {for (i = 1; i <= NF; ++i) if ($i == col) c = i; next} NR == 2 && c {print $c}' \
  "$out/sweep.csv"; }
# the evaluation's own wall time (sweep.csv's last column: the same on a resumed invocation)
ev_wall=$(awk -F, 'NR == 2 {print $NF}' "$out/sweep.csv")
particles=$(m particles) steps=$(m particle_steps)
{
  echo "# The lab's lifting-cylinder test (D = H = 100 mm) at mu_r = 0.3"
  echo
  echo "Made by \`bash experiments/lifting_cylinder/lab_size/run.sh\` on $(date -u +%Y-%m-%d), demcal $("$D" --version),"
  echo "$(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2}'), $(nproc) cores, the one seed on 2 threads"
  echo "(\`demcal sweep $cfg\`). The main job's test (S = 3, lift at 8 mm/s) with the time step $rf of the"
  echo "Rayleigh time (the main job's: 0.3) at the lab's size: fill, settle, lift, rest."
  echo
  echo "| quantity | value |"
  echo "|---|---|"
  echo "| particles | $particles |"
  echo "| wall time of the evaluation (fill, settle, lift, rest) | $(awk -v s="$ev_wall" 'BEGIN {printf "%.0f s (%.2f h)", s, s / 3600}') |"
  echo "| particle-steps (lift and rest; the fill and settle are not counted in them) | $steps |"
  echo "| lift and rest, particle-steps per second over the evaluation's wall time | $(awk -v p="$steps" -v s="$ev_wall" 'BEGIN {printf "%.2f M", p / s / 1e6}') |"
  for est in silhouette profile cone; do echo "| AoR, $est estimator | $(printf '%.2f' "$(m aor_${est}_deg)") deg |"; done
  echo
  echo "The terminal output (every invocation's, appended) is in \`$out/terminal.txt\`; the evaluation's line gives"
  echo "its particle-steps per second, the progress lines its simulated time once a minute."
  [ -z "${NOTE:-}" ] || { echo; echo "$NOTE"; }
} > "$report"
cat "$report"
