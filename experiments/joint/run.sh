#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The joint calibration at tiny size: the "lab" (a sinkhole box at mu_r = 0.3, rendered; demcal's
# PIV of its frames), then `demcal calibrate experiments/joint/tiny_joint.toml`, which fits mu_r to
# the truth's angle of repose and PIV fields at once. Copies what is committed into results/joint/.
# Usage from the repository root: bash experiments/joint/run.sh
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
d=experiments/joint
res=results/joint
rm -rf out/joint
mkdir -p "$res" out/joint
{
  echo "\$ demcal sweep $d/truth_cylinder.toml -q"; /usr/bin/time -f "wall %e s" "$DEMCAL" sweep $d/truth_cylinder.toml -q
  echo "\$ demcal run $d/truth_sinkhole.toml -q";   /usr/bin/time -f "wall %e s" "$DEMCAL" run $d/truth_sinkhole.toml -q
  echo "\$ demcal piv $d/piv.toml";                 /usr/bin/time -f "wall %e s" "$DEMCAL" piv $d/piv.toml
  echo "\$ demcal calibrate $d/tiny_joint.toml";    /usr/bin/time -f "wall %e s" "$DEMCAL" calibrate $d/tiny_joint.toml
  # the same fit with one term each: what does the angle of repose add to the PIV fields?
  echo "\$ demcal calibrate $d/tiny_piv_only.toml";  /usr/bin/time -f "wall %e s" "$DEMCAL" calibrate $d/tiny_piv_only.toml
  echo "\$ demcal calibrate $d/tiny_aor_only.toml";  /usr/bin/time -f "wall %e s" "$DEMCAL" calibrate $d/tiny_aor_only.toml
} 2>&1 | tee out/joint/terminal.txt
cp out/joint/terminal.txt out/joint/calibrate/{result.toml,evaluations.csv,objective.png,objective.pdf,information.md,information.png,information.pdf} "$res/"
cp out/joint/truth_cylinder/sweep.csv "$res/truth_cylinder.csv"
cp out/joint/calibrate_piv_only/result.toml "$res/result_piv_only.toml"
cp out/joint/calibrate_aor_only/result.toml "$res/result_aor_only.toml"
python3 $d/table.py "$res" > "$res/README.md"
echo "bash experiments/joint/run.sh   # $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version)" > "$res/COMMAND"
