#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Coverage of the PIV-field fit (issue 26 item 2): 8 twins of the small sinkhole box, each with its
# own truth mu_r (0.10-0.60) and its own lab seed (1001-1008, never a candidate's: the candidates
# drain seeds 1-6), each drained, rendered and measured by demcal's PIV like the lab's, then
# calibrated with the committed default settings (experiments/piv_twin/calibrate_independent.toml).
# Writes out/coverage/piv/<twin>/ and the table results/coverage/piv.md (experiments/coverage/table.py).
# The candidates' packings do not depend on the truth: they are made once and copied to each twin.
# Usage from the repository root: bash experiments/coverage/piv.sh
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
d=experiments/piv_twin
root=out/coverage/piv
mkdir -p "$root" results/coverage
truths=(0.10 0.17 0.24 0.31 0.38 0.45 0.52 0.60)
t0=$(date +%s)
for i in "${!truths[@]}"; do
  mu=${truths[$i]}
  lab=$((1001 + i))
  w=$root/twin$((i + 1))
  [ -f "$w/calibrate/result.toml" ] && { echo "twin $((i + 1)): done before"; continue; }
  mkdir -p "$w"
  sed -e "s|^rolling_friction = 0.3 .*|rolling_friction = $mu|" -e "s|^seed = 424242|seed = $lab|" \
      -e "s|out/piv_twin/truth|$w/truth|" $d/truth.toml > "$w/truth.toml"
  sed -e "s|../../out/piv_twin/truth|truth|g" -e "s|out/piv_twin/piv|$w/piv|" $d/piv.toml > "$w/piv.toml"
  sed -e "s|^directory = \"calibrate\"|directory = \"$w/calibrate\"|" -e "s|^known_value = 0.3 |known_value = $mu |" \
      $d/calibrate_independent.toml > "$w/calibrate.toml"
  [ -f "$w/piv/frame_0004.csv" ] || { "$DEMCAL" run "$w/truth.toml" -q; "$DEMCAL" piv "$w/piv.toml" > "$w/piv.log"; }
  if [ -d "$root/packings" ] && [ ! -d "$w/calibrate/packings" ]; then mkdir -p "$w/calibrate"; cp -r "$root/packings" "$w/calibrate/"; fi
  "$DEMCAL" calibrate "$w/calibrate.toml" -q > "$w/calibrate.log" 2>&1
  [ -d "$root/packings" ] || cp -r "$w/calibrate/packings" "$root/packings"
  echo "twin $((i + 1)): truth $mu, lab seed $lab: $(grep -E '^rolling_friction(_ci95)? ' "$w/calibrate/result.toml" | tr '\n' ' ')"
done
echo "wall $(( $(date +%s) - t0 )) s"
python3 experiments/coverage/table.py piv "$root" > results/coverage/piv.md
echo "bash experiments/coverage/piv.sh   # $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version)" >> results/coverage/piv.md
