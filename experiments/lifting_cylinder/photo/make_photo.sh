#!/usr/bin/env bash
# The committed synthetic "lab photograph" of calibrate_from_photo.toml: a demcal pile of the 30 mm
# lifting-cylinder test (quick.toml: mu_s = 0.4, mu_r = 0.3, walls of steel at the same friction)
# photographed from the side by demcal's synthetic camera (piv/pile_photo.hpp: lit from one side,
# blurred, sensor noise, the camera turned by 1 deg). Prints the [photo] numbers (scale, floor line)
# and the silhouette angle this camera sees, which the photo measurement must reproduce.
# Usage from the repository root: bash experiments/lifting_cylinder/photo/make_photo.sh
set -euo pipefail
DEMCAL=${DEMCAL:-./build/release/demcal}
d=experiments/lifting_cylinder/photo
"$DEMCAL" run experiments/lifting_cylinder/quick.toml -o out/photo_pile -q
"$DEMCAL" aor out/photo_pile/checkpoint.h5 --photo $d/lab_pile.png --photo-tilt 1.0 | tee $d/lab_pile.txt
echo "bash $d/make_photo.sh   # $(date -u +%F), $("$DEMCAL" --version)" >> $d/lab_pile.txt
