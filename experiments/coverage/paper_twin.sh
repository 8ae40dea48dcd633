#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Coverage of the PIV-field fit at the paper's geometry (issue 26 item 2): 8 twins of the loose
# D_t/B = 1 box (experiments/coverage/paper_twin/), each with its own truth mu_r (0.10-0.60) and
# its own lab seed (2001-2008, never a candidate's: the candidates drain seeds 1-6), drained,
# rendered and measured by demcal's PIV like the lab's, then calibrated with the committed settings
# (paper_twin/calibrate.toml). Writes out/coverage/paper_twin/<twin>/ and the table
# results/coverage/paper_twin.md. The candidates' packings do not depend on the truth: they are
# made once and copied to each twin. Resumes: a twin with a result is skipped.
# Usage from the repository root: bash experiments/coverage/paper_twin.sh
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
d=experiments/coverage/paper_twin
root=out/coverage/paper_twin
mkdir -p "$root" results/coverage
truths=(0.10 0.17 0.24 0.31 0.38 0.45 0.52 0.60)
t0=$(date +%s)
for i in "${!truths[@]}"; do
  mu=${truths[$i]}
  lab=$((2001 + i))
  w=$root/twin$((i + 1))
  [ -f "$w/calibrate/result.toml" ] && { echo "twin $((i + 1)): done before"; continue; }
  mkdir -p "$w"
  printf 'truth = %s\nlab_seed = %s\n' "$mu" "$lab" > "$w/twin.toml"
  sed -e "s|^rolling_friction = 0.3 .*|rolling_friction = $mu|" -e "s|^seed = 2001|seed = $lab|" \
      -e "s|out/coverage/paper_twin/truth|$w/truth|" $d/truth.toml > "$w/truth.toml"
  sed -e "s|out/coverage/paper_twin/piv|$w/piv|" $d/piv.toml > "$w/piv.toml"
  sed -e "s|^directory = \"calibrate\"|directory = \"$w/calibrate\"|" -e "s|^known_value = 0.3 |known_value = $mu |" \
      $d/calibrate.toml > "$w/calibrate.toml"
  [ -f "$w/piv/frame_0004.csv" ] || { "$DEMCAL" run "$w/truth.toml" -q; "$DEMCAL" piv "$w/piv.toml" > "$w/piv.log"; }
  if [ -d "$root/packings" ] && [ ! -d "$w/calibrate/packings" ]; then mkdir -p "$w/calibrate"; cp -r "$root/packings" "$w/calibrate/"; fi
  "$DEMCAL" calibrate "$w/calibrate.toml" -q > "$w/calibrate.log" 2>&1
  [ -d "$root/packings" ] || cp -r "$w/calibrate/packings" "$root/packings"
  echo "twin $((i + 1)): truth $mu, lab seed $lab, e core $(grep -E '^void_ratio_core' "$w/truth/summary.toml" | cut -d= -f2): $(grep -E '^rolling_friction(_ci95)? ' "$w/calibrate/result.toml" | tr '\n' ' ')"
done
echo "wall $(( $(date +%s) - t0 )) s"
python3 experiments/coverage/table.py paper "$root" > results/coverage/paper_twin.md
echo "bash experiments/coverage/paper_twin.sh   # $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version)" >> results/coverage/paper_twin.md
