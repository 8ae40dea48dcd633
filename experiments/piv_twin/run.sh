#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The PIV twin experiment with independent packings (issue 16): for each truth mu_r (0.15, 0.3,
# 0.5), render a DEM run of the box on the lab seed, run demcal's PIV on its frames, and calibrate
# mu_r to the PIV fields with candidates on packings of their own (calibrate_independent.toml);
# then the table and the pictures into results/piv/twin/. The own-packing fit of the first round
# (calibrate.toml: the candidates drain the truth's packing) is kept for comparison at mu_r = 0.3.
# Usage from the repository root: bash experiments/piv_twin/run.sh
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
d=experiments/piv_twin
res=results/piv/twin
rm -rf out/piv_twin "$res"
mkdir -p "$res" out/piv_twin
{
  for mu in 0.15 0.3 0.5; do
    w=out/piv_twin/mu$mu
    mkdir -p $w
    sed -e "s|^rolling_friction = 0.3 .*|rolling_friction = $mu|" -e "s|out/piv_twin/truth|$w/truth|" $d/truth.toml > $w/truth.toml
    sed -e "s|../../out/piv_twin/truth|truth|g" -e "s|out/piv_twin/piv|$w/piv|" $d/piv.toml > $w/piv.toml
    sed -e "s|^directory = \"calibrate\"|directory = \"$w/calibrate\"|" -e "s|^known_value = 0.3 |known_value = $mu |" $d/calibrate_independent.toml > $w/calibrate.toml
    echo "\$ demcal run $w/truth.toml -q   # truth mu_r = $mu"; /usr/bin/time -f "wall %e s" "$DEMCAL" run $w/truth.toml -q
    echo "\$ demcal piv $w/piv.toml";       /usr/bin/time -f "wall %e s" "$DEMCAL" piv $w/piv.toml
    echo "\$ demcal calibrate $w/calibrate.toml"; /usr/bin/time -f "wall %e s" "$DEMCAL" calibrate $w/calibrate.toml
    cp $w/calibrate/misfit_vs_rolling_friction.png "$res/misfit_vs_mu_r_truth$mu.png"
    cp $w/calibrate/misfit_vs_rolling_friction.pdf "$res/misfit_vs_mu_r_truth$mu.pdf"
    cp $w/calibrate/result.toml "$res/result_truth$mu.toml"
    cp $w/calibrate/information.md "$res/information_truth$mu.md"
    cp $w/calibrate/information.png "$res/information_truth$mu.png"
    cp $w/calibrate/information.pdf "$res/information_truth$mu.pdf"
  done
  # truth 0.3 once more with the subsets weighted by the lab PIV's own noise (its ZNCC)
  w=out/piv_twin/mu0.3
  sed -e 's|^window = 0.0082 .*|&\nzncc_weights = true|' -e "s|^directory = \".*\"|directory = \"$w/calibrate_zncc\"|" $w/calibrate.toml > $w/calibrate_zncc.toml
  echo "\$ demcal calibrate $w/calibrate_zncc.toml   # zncc_weights = true"; /usr/bin/time -f "wall %e s" "$DEMCAL" calibrate $w/calibrate_zncc.toml
  cp $w/calibrate_zncc/result.toml "$res/result_truth0.3_zncc_weights.toml"
  # the first round's fit on the truth's own packing (mu_r = 0.3), for comparison
  mkdir -p out/piv_twin/truth && cp -r out/piv_twin/mu0.3/truth/. out/piv_twin/truth/ && cp -r out/piv_twin/mu0.3/piv out/piv_twin/piv
  echo "\$ demcal calibrate $d/calibrate.toml   # own packing"; /usr/bin/time -f "wall %e s" "$DEMCAL" calibrate $d/calibrate.toml
} 2>&1 | tee out/piv_twin/terminal.txt
cp out/piv_twin/terminal.txt "$res/"
cp out/piv_twin/calibrate/result.toml "$res/result_own_packing.toml"
cp out/piv_twin/mu0.3/truth/frames/frame_002.png "$res/rendered_frame_20ms.png"
python3 $d/table.py out/piv_twin > "$res/README.md"
echo "bash experiments/piv_twin/run.sh   # $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version)" > "$res/COMMAND"
