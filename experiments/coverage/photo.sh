#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Coverage of the angle fit from a photograph (issue 26 item 2): the 8 lab piles of
# experiments/coverage/angle.sh (truths 0.10-0.60, lab seeds 1001-1008, the fit's own protocol),
# each photographed from the side by demcal's synthetic camera (piv/pile_photo.hpp, turned by
# 1 deg, as experiments/lifting_cylinder/photo/make_photo.sh), then calibrated with the committed
# calibrate_from_photo.toml, its [photo] numbers (scale, floor line) those the camera printed.
# Writes out/coverage/photo/twin<k>/ and results/coverage/photo.md. Run angle.sh first (its piles).
# The candidates' packings are those of angle.sh (the same [test], seeds and settle; the store checks
# their key): copied, not re-made.
# Usage from the repository root: bash experiments/coverage/photo.sh
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
cfg=experiments/lifting_cylinder/calibrate_from_photo.toml
root=out/coverage/photo
mkdir -p "$root" results/coverage
t0=$(date +%s)
for k in 1 2 3 4 5 6 7 8; do
  src=out/coverage/angle/twin$k
  w=$root/twin$k
  [ -f "$src/lab/piles/fit_eval1.h5" ] || { echo "twin $k: no lab pile (run experiments/coverage/angle.sh)"; continue; }
  mkdir -p "$w"
  cp "$src/twin.toml" "$w/twin.toml"
  [ -f "$w/fit/fit.log.h5" ] || "$DEMCAL" aor "$src/lab/piles/fit_eval1.h5" --photo "$w/pile.png" --photo-tilt 1.0 > "$w/photo.txt"
  fl=$(grep -o 'floor_line = \[[^]]*\]' "$w/photo.txt" | head -1)
  mpp=$(grep -o 'm_per_px = [0-9.e-]*' "$w/photo.txt" | head -1)
  sed -e "s|^target_photo = .*|target_photo = \"pile.png\"|" -e "s|^floor_line = \[[^]]*\]|$fl|" \
      -e "s|^m_per_px = [0-9.e-]*|$mpp|" -e "s|^directory = .*|directory = \"$w/fit\"|" "$cfg" > "$w/fit.toml"
  [ -d "$root/packings" ] || [ ! -d out/coverage/angle/packings ] || cp -r out/coverage/angle/packings "$root/packings"
  if [ -d "$root/packings" ] && [ ! -d "$w/fit/packings" ]; then mkdir -p "$w/fit"; cp -r "$root/packings" "$w/fit/"; fi
  # a twin calibrated before is re-analysed from its logs (--resume: the same evaluations, none run
  # again; the interval by this binary's rule)
  resume=""
  [ -f "$w/fit/fit.log.h5" ] && resume="--resume"
  "$DEMCAL" calibrate "$w/fit.toml" $resume -q > "$w/fit.log" 2>&1
  [ -d "$root/packings" ] || cp -r "$w/fit/packings" "$root/packings"
  echo "twin $k: $(grep truth "$w/twin.toml"), photo $(grep -o 'camera (along y): [0-9.]* deg' "$w/photo.txt"): $(grep -E '^rolling_friction(_ci95)? ' "$w/fit/result.toml" | tr '\n' ' ')"
done
echo "wall $(( $(date +%s) - t0 )) s"
python3 experiments/coverage/table.py photo "$root" > results/coverage/photo.md
echo "bash experiments/coverage/photo.sh   # $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version)" >> results/coverage/photo.md
