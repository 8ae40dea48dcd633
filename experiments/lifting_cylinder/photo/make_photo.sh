#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The committed synthetic "lab photograph" of calibrate_from_photo.toml: a demcal pile of the 30 mm
# lifting-cylinder test at mu_s = 0.4, mu_r = 0.3, made with the fit's own protocol (one evaluation
# of calibrate_from_photo.toml's [test] at mu_r = 0.3 on the lab seed 2001, which no candidate uses:
# the same fill, settle, walls of the grains' own material, time step, lift and rest as every
# candidate; issue 26: the first photograph came from quick.toml, another protocol, at 0.2 of the
# Rayleigh time and on seed 1), photographed from the side by demcal's synthetic camera
# (piv/pile_photo.hpp: lit from one side, blurred, sensor noise, the camera turned by 1 deg).
# Prints the [photo] numbers (scale, floor line) and the silhouette angle this camera sees.
# Usage from the repository root: bash experiments/lifting_cylinder/photo/make_photo.sh
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
d=experiments/lifting_cylinder/photo
w=out/photo_pile
mkdir -p $w
sed -e 's|^seeds = \[1, 2\] .*|seeds = [2001]|' -e 's|^max_evaluations = 7 .*|max_evaluations = 1|' \
    -e 's|^final_seeds = 4|final_seeds = 0|' -e 's|^target_photo = .*|target_aor = 29.0|' -e '/^\[photo\]/,/^$/d' \
    -e "s|^directory = .*|directory = \"$w/lab\"|" experiments/lifting_cylinder/calibrate_from_photo.toml > $w/lab.toml
"$DEMCAL" calibrate $w/lab.toml -q > $w/lab.log
"$DEMCAL" aor $w/lab/piles/fit_eval1.h5 --photo $d/lab_pile.png --photo-tilt 1.0 | tee $d/lab_pile.txt
echo "bash $d/make_photo.sh   # $(date -u +%F), $("$DEMCAL" --version)" >> $d/lab_pile.txt
