#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Coverage of the angle fit (issue 26 item 2): 8 twins, each a "lab" pile made by demcal with its
# own truth mu_r (0.10-0.60) on its own lab seed (1001-1008; the fit's candidates use seeds 1-6 and
# then the next unused numbers, never these), with the main job's protocol (the lab pile is one
# evaluation of calibrate_mu_r.toml at the truth on the lab seed: the same fill, settle, walls, time
# step, lift and rest as every candidate), then the main job's fit with its silhouette angle as
# target_aor and every other setting the committed default. Writes out/coverage/angle/twin<k>/
# (lab/: the pile, piles/fit_eval1.h5; fit/: the calibration) and results/coverage/angle.md.
# The candidates' packings do not depend on the truth: made once, copied to each twin.
# Usage from the repository root: bash experiments/coverage/angle.sh
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
main=experiments/lifting_cylinder/calibrate_mu_r.toml
root=out/coverage/angle
mkdir -p "$root" results/coverage
truths=(0.10 0.17 0.24 0.31 0.38 0.45 0.52 0.60)
t0=$(date +%s)
for i in "${!truths[@]}"; do
  mu=${truths[$i]}
  lab=$((1001 + i))
  w=$root/twin$((i + 1))
  [ -f "$w/fit/result.toml" ] && { echo "twin $((i + 1)): done before"; continue; }
  mkdir -p "$w"
  printf 'truth = %s\nlab_seed = %s\n' "$mu" "$lab" > "$w/twin.toml"
  sed -e "s|^seeds = \[1, 2\] .*|seeds = [$lab]|" -e 's|^max_evaluations = 7 .*|max_evaluations = 1|' \
      -e 's|^final_seeds = 4|final_seeds = 0|' -e "s|^initial = 0.2 .*|initial = $mu|" \
      -e "s|^directory = .*|directory = \"$w/lab\"|" "$main" > "$w/lab.toml"
  [ -f "$w/lab/piles/fit_eval1.h5" ] || "$DEMCAL" calibrate "$w/lab.toml" -q > "$w/lab.log" 2>&1
  angle=$(awk -F, 'NR == 2 { print $6 }' "$w/lab/evaluations.csv")
  printf 'lab_angle_deg = %s\n' "$angle" >> "$w/twin.toml"
  sed -e "s|^target_aor = 29.0|target_aor = $angle|" -e "s|^directory = .*|directory = \"$w/fit\"|" "$main" > "$w/fit.toml"
  if [ -d "$root/packings" ] && [ ! -d "$w/fit/packings" ]; then mkdir -p "$w/fit"; cp -r "$root/packings" "$w/fit/"; fi
  "$DEMCAL" calibrate "$w/fit.toml" -q > "$w/fit.log" 2>&1
  [ -d "$root/packings" ] || cp -r "$w/fit/packings" "$root/packings"
  echo "twin $((i + 1)): truth $mu, lab seed $lab, lab angle $angle deg: $(grep -E '^rolling_friction(_ci95)? ' "$w/fit/result.toml" | tr '\n' ' ')"
done
echo "wall $(( $(date +%s) - t0 )) s"
python3 experiments/coverage/table.py angle "$root" > results/coverage/angle.md
echo "bash experiments/coverage/angle.sh   # $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version)" >> results/coverage/angle.md
